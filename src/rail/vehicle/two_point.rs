//! Two-point contact as independent contact patches (thesis §3.2.2).
//!
//! Where the geometry table finds a second local minimum of the wheel/rail
//! gap within a set vertical gap of the main contact, that second point is
//! a contact patch of its own: with elastic normal contact it is loaded as
//! soon as the wheel's penetration closes its gap, with its own contact
//! angle, rolling radius, Hertz ellipse and creepages.
//!
//! Patches are followed by identity, not by role: between two table rows a
//! patch continues the patch of the neighbouring row whose wheel position is
//! nearest (within the table's jump distance). Where the main contact jumps
//! (thesis fig. 3.3: the tread contact hands over to the flange root), the
//! old main patch continues as the new second one and the other way round,
//! so the load passes from one patch to the other continuously instead of
//! being smeared over a table step. A patch found at only one of two rows
//! is continued to the other row at the detection gap, where it carries no
//! load as long as the penetration stays below that gap.

use super::contact_patch::{unit_contact, Patch, UnitContact};
use crate::rail::geometry::{GeometryRow, SideContact};
use crate::rail::hertz::Material;
use crate::rail::table::SideGeometry;
use thiserror::Error;

/// The wheel and rail profiles conform at a table row: no Hertz ellipse.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
#[error("at y = {:.2} mm the wheel and rail profiles conform (no Hertz ellipse)", .y * 1e3)]
pub(crate) struct ConformingProfiles {
    /// The row's lateral displacement [m].
    pub y: f64,
}

/// A patch at a table row, with its position on the wheel for matching.
#[derive(Clone, Copy, Debug)]
struct RowPatch {
    patch: Patch,
    wheel_position: f64,
    main: bool,
}

/// The patches between two neighbouring table rows.
#[derive(Clone, Debug, Default)]
struct KnotInterval {
    /// The main contact at the first row continues as the main contact at
    /// the second: the table's interpolant gives it, and `pairs` holds the
    /// other patches only. Otherwise `pairs` holds every patch.
    main_continues: bool,
    /// Each patch at (first row, second row).
    pairs: Vec<(Patch, Patch)>,
}

/// The right wheel's patches in every table interval.
#[derive(Clone, Debug)]
pub(crate) struct PatchTracks {
    y: Vec<f64>,
    intervals: Vec<KnotInterval>,
}

/// At most four patches per wheel at one lateral position (two rows of two
/// patches that match nowhere), and whether the main contact continues.
pub(crate) type PatchList = ([Option<Patch>; 4], bool);

fn row_patch(contact: &SideContact, main: bool, material: &Material) -> Option<RowPatch> {
    let geometry = SideGeometry {
        rolling_radius: contact.rolling_radius,
        contact_angle: contact.contact_angle,
        lateral_distance: contact.lateral_distance,
        wheel_curvature: contact.wheel_curvature,
        rail_curvature: contact.rail_curvature,
        roll: 0.0,
        height: 0.0,
    };
    let unit = unit_contact(&geometry, material)?;
    Some(RowPatch {
        patch: Patch {
            rolling_radius: contact.rolling_radius,
            contact_angle: contact.contact_angle,
            lateral_distance: contact.lateral_distance,
            gap: contact.gap,
            unit,
        },
        wheel_position: contact.wheel_position,
        main,
    })
}

/// `patch` with its gap opened to at least `gap` [m].
fn at_gap(patch: Patch, gap: f64) -> Patch {
    Patch {
        gap: patch.gap.max(gap),
        ..patch
    }
}

impl PatchTracks {
    /// From the table rows (the right wheel's main and second contacts),
    /// the distance along the wheel above which two contacts are different
    /// patches [m], and the gap within which second contacts were detected
    /// [m]. A second contact whose profiles conform (no Hertz ellipse) is
    /// left out; a main one is an error.
    pub fn new(
        rows: &[GeometryRow],
        jump: f64,
        detection_gap: f64,
        material: &Material,
    ) -> Result<Self, ConformingProfiles> {
        let mut per_row = Vec::with_capacity(rows.len());
        for row in rows {
            let main =
                row_patch(&row.right, true, material).ok_or(ConformingProfiles { y: row.y })?;
            let mut patches = vec![main];
            if let Some(second) = row
                .right_second
                .and_then(|c| row_patch(&c, false, material))
            {
                patches.push(second);
            }
            per_row.push(patches);
        }
        let intervals = per_row
            .windows(2)
            .map(|w| Self::interval(&w[0], &w[1], jump, detection_gap))
            .collect();
        Ok(Self {
            y: rows.iter().map(|r| r.y).collect(),
            intervals,
        })
    }

    /// Match the patches of two neighbouring rows by their wheel positions,
    /// nearest first.
    fn interval(first: &[RowPatch], second: &[RowPatch], jump: f64, gap: f64) -> KnotInterval {
        let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
        for (i, a) in first.iter().enumerate() {
            for (j, b) in second.iter().enumerate() {
                let distance = (a.wheel_position - b.wheel_position).abs();
                if distance <= jump {
                    candidates.push((distance, i, j));
                }
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut used_first, mut used_second) =
            (vec![false; first.len()], vec![false; second.len()]);
        let mut matched = Vec::new();
        for (_, i, j) in candidates {
            if !used_first[i] && !used_second[j] {
                used_first[i] = true;
                used_second[j] = true;
                matched.push((i, j));
            }
        }
        let main_continues = matched
            .iter()
            .any(|&(i, j)| first[i].main && second[j].main);
        let mut pairs = Vec::new();
        for &(i, j) in &matched {
            if !(main_continues && first[i].main) {
                pairs.push((first[i].patch, second[j].patch));
            }
        }
        for (i, a) in first.iter().enumerate() {
            if !used_first[i] {
                pairs.push((a.patch, at_gap(a.patch, gap)));
            }
        }
        for (j, b) in second.iter().enumerate() {
            if !used_second[j] {
                pairs.push((at_gap(b.patch, gap), b.patch));
            }
        }
        KnotInterval {
            main_continues,
            pairs,
        }
    }

    /// The right wheel's patches at table coordinate `y` [m] (linear
    /// between rows), other than the main contact when that continues
    /// through the interval (the bool): the caller then takes the main
    /// contact from the table's own interpolant. `y` must lie in the table.
    pub fn at(&self, y: f64) -> PatchList {
        let k = crate::util::knot_interval(&self.y, y);
        let interval = &self.intervals[k];
        let t = ((y - self.y[k]) / (self.y[k + 1] - self.y[k])).clamp(0.0, 1.0);
        let mix = |a: f64, b: f64| a + t * (b - a);
        let mut list = [None; 4];
        for (slot, (a, b)) in list.iter_mut().zip(&interval.pairs) {
            *slot = Some(Patch {
                rolling_radius: mix(a.rolling_radius, b.rolling_radius),
                contact_angle: mix(a.contact_angle, b.contact_angle),
                lateral_distance: mix(a.lateral_distance, b.lateral_distance),
                gap: mix(a.gap, b.gap),
                unit: UnitContact {
                    a: mix(a.unit.a, b.unit.a),
                    b: mix(a.unit.b, b.unit.b),
                    approach: mix(a.unit.approach, b.unit.approach),
                },
            });
        }
        (list, interval.main_continues)
    }
}
