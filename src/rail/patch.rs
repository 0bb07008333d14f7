//! The non-Hertzian contact patch of a wheel on its rail at one lateral
//! wheelset displacement, from the real profiles (thesis §3.2 and fig. 5.9:
//! where the rail's curvature jumps, Hertz's ellipse is not the patch).
//!
//! The undeformed separation is taken in the contact plane at the rigid
//! contact point: laterally (coordinate `t` along the tangent, positive
//! towards the field side) it is the distance along the contact normal
//! between the two cross-sections, as the profiles give it; longitudinally
//! the wheel's rolling circle adds `x² cos δ / (2 r)` (the relative
//! curvature Hertz uses, rail straight). The pressures then come from the
//! half-space QP of [`crate::rail::normal_contact`].

use super::geometry::{contact_section, ContactSection, SideContact, TrackSetup};
use super::hertz::{hertz_contact, HertzContact, Material};
use super::normal_contact::{solve_normal_contact, ContactGrid, NormalContactSolution};
use super::profile::Profile;
use thiserror::Error;

/// The patch at one wheelset position.
#[derive(Clone, Debug)]
pub struct ContactPatch {
    /// The rigid contact (right wheel) it is built around.
    pub contact: SideContact,
    /// Hertz's ellipse from the curvatures at the contact point (`None`
    /// where the profiles conform there).
    pub hertz: Option<HertzContact>,
    /// The grid: `x` longitudinal, `y` the lateral contact-plane coordinate
    /// `t` [m].
    pub grid: ContactGrid,
    /// Undeformed separation per element [m] (`+∞`: left out, too far to
    /// touch).
    pub separation: Vec<f64>,
    /// The pressures and their summary.
    pub solution: NormalContactSolution,
    /// Lateral extent `(t_min, t_max)` of the loaded elements [m].
    pub lateral_extent: (f64, f64),
    /// Largest |x| of the loaded elements [m].
    pub longitudinal_half_length: f64,
}

/// Why a patch could not be computed.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{0}")]
pub struct PatchError(pub String);

/// A cross-section in contact-plane coordinates `(t, n)`, ordered in `t`.
fn in_contact_plane(points: &[(f64, f64)], origin: (f64, f64), angle: f64) -> Vec<(f64, f64)> {
    let (sin, cos) = angle.sin_cos();
    points
        .iter()
        .map(|&(y, z)| {
            let (dy, dz) = (y - origin.0, z - origin.1);
            (dy * cos + dz * sin, -dy * sin + dz * cos)
        })
        .collect()
}

/// `n(t)` by linear interpolation, `None` outside the samples.
fn height_at(curve: &[(f64, f64)], t: f64) -> Option<f64> {
    if curve.len() < 2 || t < curve[0].0 || t > curve[curve.len() - 1].0 {
        return None;
    }
    let k = curve.partition_point(|p| p.0 < t).clamp(1, curve.len() - 1);
    let (a, b) = (curve[k - 1], curve[k]);
    Some(a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0))
}

/// The part of a cross-section (ordered along the profile) around the
/// contact point over which `t` runs one way, ordered by increasing `t`: a
/// flange turning away beyond 90° from the contact plane ends it.
fn monotone_run(curve: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if curve.len() < 2 {
        return curve.to_vec();
    }
    let centre = (0..curve.len())
        .min_by(|&i, &j| curve[i].0.abs().total_cmp(&curve[j].0.abs()))
        .unwrap_or(0)
        .min(curve.len() - 2);
    let rising = curve[centre + 1].0 > curve[centre].0;
    let forward = |a: f64, b: f64| if rising { b > a } else { b < a };
    let mut start = centre;
    while start > 0 && forward(curve[start - 1].0, curve[start].0) {
        start -= 1;
    }
    let mut end = centre + 1;
    while end + 1 < curve.len() && forward(curve[end].0, curve[end + 1].0) {
        end += 1;
    }
    let mut run = curve[start..=end].to_vec();
    if !rising {
        run.reverse();
    }
    run
}

/// Lateral separation `h(t)` [m] of a contact section along the contact
/// normal, sampled on the wheel's points where both sections are functions
/// of `t`.
fn lateral_separation(section: &ContactSection) -> Vec<(f64, f64)> {
    let contact = &section.row.right;
    let origin = (contact.rail_lateral, contact.height);
    let wheel = monotone_run(&in_contact_plane(
        &section.wheel,
        origin,
        contact.contact_angle,
    ));
    let rail = monotone_run(&in_contact_plane(
        &section.rail,
        origin,
        contact.contact_angle,
    ));
    wheel
        .iter()
        .filter_map(|&(t, n)| height_at(&rail, t).map(|r| (t, n - r)))
        .collect()
}

/// The contact patch of the right wheel with the wheelset at lateral
/// displacement `y` [m] (the left wheel at `y` is the right one at `−y`),
/// pressed with `normal_force` [N], on `elements` across the patch's
/// possible extent in each direction (at most `(elements + 1)²` unknowns,
/// about π/4 of them able to touch).
///
/// The grid covers the interval about the contact point where the
/// separation is below a bound `T` (1.3 × Hertz's approach, or 50 µm
/// without Hertz) and leaves the rest out; if the approach comes out above
/// `T`, `T` is doubled and the patch solved again, so no element that could
/// touch is left out.
pub fn contact_patch(
    wheel: &Profile,
    rail: &Profile,
    setup: &TrackSetup,
    y: f64,
    normal_force: f64,
    material: &Material,
    elements: usize,
) -> Result<ContactPatch, PatchError> {
    if !(normal_force > 0.0 && normal_force.is_finite()) {
        return Err(PatchError(format!(
            "the normal force must be positive (got {normal_force} N)"
        )));
    }
    if !(4..=100).contains(&elements) {
        return Err(PatchError(format!(
            "{elements} elements across the patch: use 4 to 100 (the dense QP takes about 10 s at 64 and grows as the sixth power)"
        )));
    }
    // 20 mm of profile either side, sampled every 10 µm.
    let section = contact_section(wheel, rail, setup, y, 0.02, 1e-5)
        .map_err(|e| PatchError(e.to_string()))?;
    let contact = section.row.right;
    let lateral = lateral_separation(&section);
    if lateral.len() < 3 {
        return Err(PatchError(
            "the cross-sections do not overlap around the contact point".into(),
        ));
    }
    let centre = (0..lateral.len())
        .min_by(|&i, &j| lateral[i].0.abs().total_cmp(&lateral[j].0.abs()))
        .expect("samples");
    let longitudinal = 0.5 * contact.contact_angle.cos() / contact.rolling_radius;
    let hertz = hertz_contact(
        longitudinal,
        0.5 * (contact.wheel_curvature + contact.rail_curvature),
        normal_force,
        material,
    );
    let mut bound = hertz.as_ref().map_or(5e-5, |h| 1.3 * h.approach);
    for _ in 0..6 {
        // The lateral interval around the contact point where h < bound: a
        // second contact beyond a gap larger than the bound is a patch of
        // its own (thesis §3.2.2), a nearer one joins this patch.
        let (mut first, mut last) = (centre, centre);
        while first > 0 && lateral[first - 1].1 < bound {
            first -= 1;
        }
        while last + 1 < lateral.len() && lateral[last + 1].1 < bound {
            last += 1;
        }
        if first == 0 || last + 1 == lateral.len() {
            return Err(PatchError(format!(
                "the profiles stay within {:.1} µm of each other to the end of the compared sections: the contact is too conformal for this tool",
                bound * 1e6
            )));
        }
        let (t0, t1) = (lateral[first].0, lateral[last].0);
        let region = (lateral[first - 1].0, lateral[last + 1].0);
        let step = (t1 - t0) / elements as f64;
        let half_length = (bound / longitudinal).sqrt();
        let step_x = 2.0 * half_length / elements as f64;
        let grid = ContactGrid {
            x0: -half_length - 0.5 * step_x,
            x1: half_length + 0.5 * step_x,
            nx: elements + 1,
            y0: t0 - 0.5 * step,
            y1: t1 + 0.5 * step,
            ny: elements + 1,
            // The rolling circle's term is even in x.
            mirror_x: true,
        };
        let separation_at = |x: f64, t: f64| -> f64 {
            if t <= region.0 || t >= region.1 {
                return f64::INFINITY;
            }
            match height_at(&lateral, t) {
                Some(h) => {
                    let total = h + longitudinal * x * x;
                    if total < bound {
                        total
                    } else {
                        f64::INFINITY
                    }
                }
                None => f64::INFINITY,
            }
        };
        let separation: Vec<f64> = (0..grid.len())
            .map(|k| {
                let (x, t) = grid.centre(k);
                separation_at(x, t)
            })
            .collect();
        let solution = solve_normal_contact(&grid, separation_at, normal_force, material)
            .map_err(|e| PatchError(e.to_string()))?;
        if solution.approach >= bound {
            bound *= 2.0;
            continue;
        }
        let peak = solution.peak_pressure;
        let loaded: Vec<(f64, f64)> = (0..grid.len())
            .filter(|&k| solution.pressure[k] > 1e-6 * peak)
            .map(|k| grid.centre(k))
            .collect();
        let (dx, dy) = grid.element();
        let lateral_extent = (
            loaded.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) - 0.5 * dy,
            loaded.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max) + 0.5 * dy,
        );
        let longitudinal_half_length =
            loaded.iter().map(|p| p.0.abs()).fold(0.0, f64::max) + 0.5 * dx;
        return Ok(ContactPatch {
            contact,
            hertz,
            grid,
            separation,
            solution,
            lateral_extent,
            longitudinal_half_length,
        });
    }
    Err(PatchError(
        "the approach kept exceeding the separation bound after six doublings".into(),
    ))
}
