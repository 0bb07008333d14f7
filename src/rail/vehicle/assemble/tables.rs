//! A table contact's prepared data: the contact geometry table from the
//! profiles (thesis §3.1) with its interpolation, the Hertz ellipses at
//! unit load along it (§3.2.1) and the second contact patches of two-point
//! zones (§3.2.2).

use super::defaults;
use crate::field::FieldError;
use crate::rail::creep::CreepLaw;
use crate::rail::geometry::{
    geometry_table, GeometryParams, GeometryTable, RailPlacement, TrackSetup,
};
use crate::rail::hertz::Material;
use crate::rail::table::{monotone_slopes, ContactTable, Interpolation, Side};
use crate::rail::vehicle::contact_patch::{main_patch, unit_contact, UnitContact};
use crate::rail::vehicle::spec::{CreepLawSpec, InterpolationSpec, TableSpec};
use crate::rail::vehicle::table_contact::{NormalLaw, TableContact};
use crate::rail::vehicle::two_point::PatchTracks;
use crate::rail::vehicle::VehicleFiles;

const FIELD: &str = "model.contact";

/// The creep law of a table contact, its FASTSIM grid checked.
fn creep_law(t: &TableSpec) -> Result<CreepLaw, FieldError> {
    Ok(match t.law {
        CreepLawSpec::ShenHedrickElkins => CreepLaw::ShenHedrickElkins,
        CreepLawSpec::Linear => CreepLaw::Linear,
        CreepLawSpec::Fastsim => {
            let grid = t.fastsim_grid.unwrap_or(defaults::FASTSIM_GRID);
            if !defaults::FASTSIM_GRIDS.contains(&grid) {
                return Err(FieldError::new(
                    format!("{FIELD}.fastsim_grid"),
                    format!(
                        "{grid} strips and elements: use {} to {}",
                        defaults::FASTSIM_GRIDS.start(),
                        defaults::FASTSIM_GRIDS.end()
                    ),
                ));
            }
            CreepLaw::Fastsim {
                strips: grid,
                elements: grid,
            }
        }
    })
}

/// The track set-up and the table's parameters of a table contact.
fn geometry_settings(
    t: &TableSpec,
    normal: Option<NormalLaw>,
) -> Result<(TrackSetup, GeometryParams), FieldError> {
    let track = TrackSetup::default();
    let setup = TrackSetup {
        rails: RailPlacement::Gauge {
            gauge: t.gauge.unwrap_or(defaults::GAUGE),
            depth: defaults::GAUGE_DEPTH,
        },
        inclination: t.inclination.unwrap_or(track.inclination),
        nominal_radius: t.radius.unwrap_or(track.nominal_radius),
        ..track
    };
    if let Some(gap) = t.two_point_gap {
        if normal.is_none() {
            return Err(FieldError::new(
                format!("{FIELD}.two_point_gap"),
                "independent second contact patches need elastic normal contact (\"normal\"): with quasi-static normal forces the load cannot be shared between two patches",
            ));
        }
        if !(gap > 0.0 && gap <= defaults::MAX_TWO_POINT_GAP) {
            return Err(FieldError::new(
                format!("{FIELD}.two_point_gap"),
                format!(
                    "{gap} m is not a gap in (0, {}] m",
                    defaults::MAX_TWO_POINT_GAP
                ),
            ));
        }
    }
    let table = GeometryParams::default();
    let params = GeometryParams {
        range: t.range.unwrap_or(defaults::TABLE_RANGE),
        step: t.step.unwrap_or(defaults::TABLE_STEP),
        two_point_gap: t.two_point_gap.unwrap_or(table.two_point_gap),
        // No knot at the centred position: small orbits about it, and the
        // normal-form coefficients there, see one smooth cubic.
        staggered: true,
        ..table
    };
    Ok((setup, params))
}

/// The Hertz ellipses at 1 N at every table row (the right wheel's), and
/// their knot slopes for a smooth interpolant (empty for linear).
fn unit_contacts(
    table: &ContactTable,
    unit_y: &[f64],
    material: &Material,
) -> Result<(Vec<UnitContact>, Vec<[f64; 3]>), FieldError> {
    let mut axes = Vec::with_capacity(unit_y.len());
    for &y in unit_y {
        let g = table
            .side(Side::Right, y)
            .map_err(|e| FieldError::new(FIELD, e.to_string()))?;
        let a = unit_contact(&g, material).ok_or_else(|| {
            FieldError::new(
                FIELD,
                format!(
                    "at y = {:.2} mm the wheel and rail profiles conform (no Hertz ellipse)",
                    y * 1e3
                ),
            )
        })?;
        axes.push(a);
    }
    // The unit contacts follow the table's interpolant: smooth where it is.
    let slopes = match table.interpolation() {
        Interpolation::Linear => Vec::new(),
        Interpolation::CubicSpline | Interpolation::Monotone => {
            let column = |f: fn(&UnitContact) -> f64| -> Vec<f64> {
                monotone_slopes(unit_y, &axes.iter().map(f).collect::<Vec<_>>())
            };
            let (a, b, q) = (column(|u| u.a), column(|u| u.b), column(|u| u.approach));
            (0..unit_y.len()).map(|k| [a[k], b[k], q[k]]).collect()
        }
    };
    Ok((axes, slopes))
}

/// The geometry table of the profiles read before assembly.
fn geometry(
    t: &TableSpec,
    files: &mut VehicleFiles,
    normal: Option<NormalLaw>,
) -> Result<(GeometryTable, GeometryParams), FieldError> {
    let unread = |key: &str| {
        Err(FieldError::new(
            format!("{FIELD}.{key}"),
            "the profile was not read before assembly",
        ))
    };
    let wheel = files.wheel.take().unwrap_or_else(|| unread("wheel"))?;
    let rail = files.rail.take().unwrap_or_else(|| unread("rail"))?;
    let (setup, params) = geometry_settings(t, normal)?;
    let geometry = geometry_table(&wheel, &rail, &setup, &params).map_err(|e| {
        FieldError::new(
            FIELD,
            format!("the contact geometry cannot be computed: {e}"),
        )
    })?;
    Ok((geometry, params))
}

/// Quantity ids of a table contact's loads and creep settings.
pub(super) struct Quantities {
    /// Static load per wheel [N].
    pub wheel_load: usize,
    /// Coefficient of adhesion μ [-].
    pub friction: usize,
    /// Factors on Kalker's C11, C22, C23/C33 [-].
    pub creep_factors: [usize; 3],
}

/// The prepared table contact: geometry, unit contacts, patches.
pub(super) fn table_contact(
    t: &TableSpec,
    files: &mut VehicleFiles,
    quantities: Quantities,
    normal: Option<NormalLaw>,
) -> Result<TableContact, FieldError> {
    let Quantities {
        wheel_load,
        friction,
        creep_factors,
    } = quantities;
    // The cheap fields first: a wrong FASTSIM grid is reported before the
    // geometry table is computed.
    let law = creep_law(t)?;
    let interpolation = match t.interpolation {
        InterpolationSpec::Linear => Interpolation::Linear,
        InterpolationSpec::Cubic => Interpolation::CubicSpline,
        InterpolationSpec::Monotone => Interpolation::Monotone,
    };
    if let Some(width) = t.curvature_smoothing {
        if !(width.is_finite() && width > 0.0) {
            return Err(FieldError::new(
                format!("{FIELD}.curvature_smoothing"),
                format!("{width} m is not a positive width"),
            ));
        }
    }
    let (mut geometry, params) = geometry(t, files, normal)?;
    if let Some(width) = t.curvature_smoothing {
        crate::rail::table::smooth_curvatures(&mut geometry, width);
    }
    let table =
        ContactTable::new(&geometry, interpolation).map_err(|e| FieldError::new(FIELD, e))?;
    let material = Material::default();
    let unit_y: Vec<f64> = geometry.rows.iter().map(|r| r.y).collect();
    let (unit_contacts, unit_slopes) = unit_contacts(&table, &unit_y, &material)?;
    let centre = table
        .side(Side::Right, 0.0)
        .map_err(|e| FieldError::new(FIELD, e.to_string()))?;
    let patches = match t.two_point_gap {
        Some(gap) => Some(
            PatchTracks::new(&geometry.rows, params.jump, gap, &material)
                .map_err(|e| FieldError::new(FIELD, e))?,
        ),
        None => None,
    };
    let mut contact = TableContact {
        table,
        patches,
        centre_patches: Vec::new(),
        unit_slopes,
        unit_y,
        unit_contacts,
        centre,
        law,
        material,
        wheel_load,
        friction,
        creep_factors,
        normal,
    };
    // Every patch of the centred wheelset, the main contact first with the
    // unit contact its interpolant gives at y = 0.
    contact.centre_patches = vec![main_patch(&contact.centre, contact.unit_at(0.0))];
    if let Some(tracks) = &contact.patches {
        let (others, main_continues) = tracks.at(0.0);
        if !main_continues {
            return Err(FieldError::new(
                format!("{FIELD}.two_point_gap"),
                "the main contact jumps next to y = 0; choose a smaller table step",
            ));
        }
        contact.centre_patches.extend(others.into_iter().flatten());
    }
    Ok(contact)
}
