//! The track's alignment in plan and its cant (thesis §2.5): straight
//! track, circular curves of radius R (positive: a right-hand curve) and
//! transition curves between them, along which the curvature 1/R and the
//! cant h change linearly with the distance s along the track (the clothoid
//! with a linear cant ramp; its lateral offset is the third-order parabola
//! of the footnote to table 2.2).
//!
//! Small angles between nearby track frames, as in eqs. 2.16–2.17: the
//! heading Θ(s) = ∫ 1/R ds, and the lateral offset of a point a distance Δs
//! ahead from the tangent at s is ∫ (Θ − Θ(s)) ds.

use crate::util::knot_interval;
use thiserror::Error;

/// One section of a layout: over `length` [m] the curvature and the cant
/// go linearly from their start to their end values (equal ends: a straight
/// or a circular curve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    /// Length along the track centre line [m].
    pub length: f64,
    /// Curvature 1/R at the start and the end [1/m] (positive: curving to
    /// the right).
    pub curvature: [f64; 2],
    /// Cant at the start and the end [m] (positive: left rail raised).
    pub cant: [f64; 2],
}

/// Where a point of the track is and how it curves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackPlace {
    /// Distance along the track [m].
    pub s: f64,
    /// Curvature 1/R [1/m].
    pub curvature: f64,
    /// d(1/R)/ds [1/m²].
    pub curvature_slope: f64,
    /// Cant h [m].
    pub cant: f64,
    /// dh/ds [-].
    pub cant_slope: f64,
    /// Heading Θ = ∫ 1/R ds from the layout's start [rad].
    pub heading: f64,
}

/// A layout: sections one after the other from s = 0. Before s = 0 the
/// track continues as the first section starts, after the end as the last
/// one ends.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackLayout {
    sections: Vec<Section>,
    /// Start of each section [m], and the end of the last one.
    starts: Vec<f64>,
    /// Heading at each start [rad].
    headings: Vec<f64>,
}

/// Why sections do not make a layout.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum LayoutError {
    /// The layout has no sections.
    #[error("a layout needs at least one section")]
    Empty,
    /// A section's length is not positive.
    #[error("section {section}: length {length} m must be positive")]
    Length {
        /// The section's index.
        section: usize,
        /// Its length [m].
        length: f64,
    },
    /// A section's curvature or cant is not finite.
    #[error("section {section}: curvature and cant must be finite")]
    NotFinite {
        /// The section's index.
        section: usize,
    },
}

impl TrackLayout {
    /// A layout from its sections, each of positive finite length with
    /// finite curvatures and cants; the message says which section is wrong.
    pub fn new(sections: Vec<Section>) -> Result<Self, LayoutError> {
        if sections.is_empty() {
            return Err(LayoutError::Empty);
        }
        let mut starts = vec![0.0];
        let mut headings = vec![0.0];
        for (k, section) in sections.iter().enumerate() {
            if !(section.length.is_finite() && section.length > 0.0) {
                return Err(LayoutError::Length {
                    section: k,
                    length: section.length,
                });
            }
            if !section
                .curvature
                .iter()
                .chain(&section.cant)
                .all(|v| v.is_finite())
            {
                return Err(LayoutError::NotFinite { section: k });
            }
            let l = section.length;
            let [k0, k1] = section.curvature;
            starts.push(starts[k] + l);
            headings.push(headings[k] + 0.5 * (k0 + k1) * l);
        }
        Ok(TrackLayout {
            sections,
            starts,
            headings,
        })
    }

    /// Total length of the sections [m].
    pub fn length(&self) -> f64 {
        *self.starts.last().expect("non-empty")
    }

    /// The section holding `s` and the distance from its start [m]; outside
    /// the layout, the first or last section with the distance clamped.
    fn locate(&self, s: f64) -> (usize, f64) {
        let k = knot_interval(&self.starts, s);
        let section = &self.sections[k];
        (k, (s - self.starts[k]).clamp(0.0, section.length))
    }

    /// Curvature, cant, their slopes and the heading at `s` [m].
    pub fn at(&self, s: f64) -> TrackPlace {
        let (k, u) = self.locate(s);
        let section = &self.sections[k];
        let l = section.length;
        let inside = s >= 0.0 && s <= self.length();
        let curvature_slope = (section.curvature[1] - section.curvature[0]) / l;
        let cant_slope = (section.cant[1] - section.cant[0]) / l;
        let curvature = section.curvature[0] + curvature_slope * u;
        // Beyond the ends the track keeps the end's curvature, so the heading
        // goes on turning at that rate.
        let beyond = s - self.starts[k] - u;
        TrackPlace {
            s,
            curvature,
            curvature_slope: if inside { curvature_slope } else { 0.0 },
            cant: section.cant[0] + cant_slope * u,
            cant_slope: if inside { cant_slope } else { 0.0 },
            heading: self.headings[k]
                + section.curvature[0] * u
                + 0.5 * curvature_slope * u * u
                + curvature * beyond,
        }
    }

    /// Lateral offset [m] of the track centre at `s_to` from the tangent at
    /// `s_from`, to the right positive: ∫ (Θ(s) − Θ(s_from)) ds over
    /// [s_from, s_to], summed section by section so that no large headings
    /// cancel.
    pub fn lateral_offset(&self, s_from: f64, s_to: f64) -> f64 {
        if s_to < s_from {
            // The offset of the earlier point from the later tangent, seen
            // from the earlier tangent: ∫_{to}^{from} (Θ − Θ_from) ds, negated.
            let back = self.at(s_from).heading;
            return -self.integral_of_heading_less(back, s_to, s_from);
        }
        let from = self.at(s_from).heading;
        self.integral_of_heading_less(from, s_from, s_to)
    }

    /// ∫_{a}^{b} (Θ(s) − reference) ds for a ≤ b.
    fn integral_of_heading_less(&self, reference: f64, a: f64, b: f64) -> f64 {
        let mut total = 0.0;
        let mut s = a;
        while s < b {
            // The next section boundary ahead: the heading is one polynomial
            // up to it.
            let next = self.starts.iter().copied().find(|&k| k > s).unwrap_or(b);
            let end = next.min(b);
            let start_place = self.at(s);
            let (kappa, slope) = (start_place.curvature, start_place.curvature_slope);
            let w = end - s;
            // Θ(s + v) = Θ(s) + κ v + slope v²/2 on the piece.
            total += (start_place.heading - reference) * w
                + 0.5 * kappa * w * w
                + slope * w * w * w / 6.0;
            s = end;
        }
        total
    }
}

/// The cant angle β [rad] of cant `cant` [m] over the distance between the
/// rails' contact points `base` [m] (thesis: β = h/1.5).
pub fn cant_angle(cant: f64, base: f64) -> f64 {
    (cant / base).clamp(-1.0, 1.0).asin()
}

/// Test layouts: a straight, a transition and a circle of curvature
/// `curvature` [1/m] and cant `cant` [m], with the lengths [m] given.
#[cfg(test)]
pub(crate) fn into_curve(lengths: [f64; 3], curvature: f64, cant: f64) -> TrackLayout {
    let section = |length, from: (f64, f64), to: (f64, f64)| Section {
        length,
        curvature: [from.0, to.0],
        cant: [from.1, to.1],
    };
    let (flat, curve) = ((0.0, 0.0), (curvature, cant));
    TrackLayout::new(vec![
        section(lengths[0], flat, flat),
        section(lengths[1], flat, curve),
        section(lengths[2], curve, curve),
    ])
    .expect("valid test layout")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clothoid() -> TrackLayout {
        // 100 m straight, a 60 m transition to R = 300 m with 90 mm cant,
        // then 200 m of the curve.
        into_curve([100.0, 60.0, 200.0], 1.0 / 300.0, 0.09)
    }

    #[test]
    fn clothoid_heading_and_offset_are_the_third_order_parabola() {
        // In the transition, Θ = κ u²/(2L) and the offset from the straight
        // is κ u³/(6L) (table 2.2's footnote); exact for polynomials, so
        // 1e-12 m is rounding.
        let layout = clothoid();
        let (k, l) = (1.0 / 300.0, 60.0);
        for u in [0.0, 7.5, 30.0, 59.0, 60.0] {
            let place = layout.at(100.0 + u);
            assert!((place.heading - k * u * u / (2.0 * l)).abs() < 1e-15);
            assert!((place.curvature - k * u / l).abs() < 1e-15);
            assert!((place.cant - 0.09 * u / l).abs() < 1e-15);
            let offset = layout.lateral_offset(90.0, 100.0 + u);
            assert!((offset - k * u.powi(3) / (6.0 * l)).abs() < 1e-12, "{u}");
        }
        // Into the circle: heading κL/2 at its start, then κ per metre.
        let place = layout.at(200.0);
        assert!((place.heading - (k * l / 2.0 + k * 40.0)).abs() < 1e-15);
        assert_eq!(place.curvature_slope, 0.0);
    }

    #[test]
    fn offsets_in_a_circle_are_the_chord_rise() {
        // Inside the circle the offset of a point Δs ahead is κ Δs²/2,
        // and behind it is the same (the circle is symmetric about any radius).
        let layout = clothoid();
        let k = 1.0 / 300.0;
        for ds in [1.0, 6.0, 12.5] {
            let ahead = layout.lateral_offset(250.0, 250.0 + ds);
            let behind = layout.lateral_offset(250.0, 250.0 - ds);
            assert!((ahead - k * ds * ds / 2.0).abs() < 1e-12);
            assert!((behind - k * ds * ds / 2.0).abs() < 1e-12);
        }
        // Beyond the end the curve goes on.
        let ahead = layout.lateral_offset(400.0, 410.0);
        assert!((ahead - k * 50.0).abs() < 1e-12);
        // Before the start it is straight.
        assert!(layout.lateral_offset(-50.0, -40.0).abs() < 1e-15);
    }

    #[test]
    fn bad_sections_are_refused() {
        let bad = Section {
            length: 0.0,
            curvature: [0.0, 0.0],
            cant: [0.0, 0.0],
        };
        let error = TrackLayout::new(vec![bad]).unwrap_err().to_string();
        assert!(error.contains("section 0"), "{error}");
        assert!(TrackLayout::new(Vec::new()).is_err());
    }
}
