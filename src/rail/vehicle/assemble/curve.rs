//! Curves and cant (thesis §2.5): a steady curve whose radius and cant may
//! be parameter expressions, or a layout of sections run through at V.
//! Elements between bodies must then have ends that meet, since the
//! bodies' positions place their track frames.

use super::{defaults, Assembly, Requirement};
use crate::field::FieldError;
use crate::rail::curve::{Section, TrackLayout};
use crate::rail::vehicle::curving::Curve;
use crate::rail::vehicle::spec::{CurveSpec, Quantity, SectionSpec};

const FIELD: &str = "model.curve";

impl Assembly<'_> {
    /// The curve of the description.
    pub(super) fn curve(&mut self, spec: &CurveSpec) -> Result<Curve, FieldError> {
        let base = spec.cant_base.unwrap_or(defaults::CANT_BASE);
        if !(base.is_finite() && base > 0.0) {
            return Err(FieldError::new(
                format!("{FIELD}.cant_base"),
                format!("{base} m is not a positive distance"),
            ));
        }
        match (&spec.radius, &spec.sections) {
            (Some(radius), None) => self.steady_curve(spec, radius, base),
            (None, Some(sections)) => {
                if spec.cant.is_some() {
                    return Err(FieldError::new(
                        format!("{FIELD}.cant"),
                        "with sections, each section gives its own cant",
                    ));
                }
                let layout = TrackLayout::new(layout_sections(sections, base)?)
                    .map_err(|e| FieldError::new(format!("{FIELD}.sections"), e))?;
                let start = spec.start.unwrap_or(0.0);
                if !start.is_finite() {
                    return Err(FieldError::new(
                        format!("{FIELD}.start"),
                        "must be a finite position",
                    ));
                }
                Ok(Curve::Layout {
                    layout,
                    start,
                    base,
                })
            }
            (Some(_), Some(_)) => Err(FieldError::new(
                FIELD,
                "give either radius (a steady curve) or sections (a layout), not both",
            )),
            (None, None) => Err(FieldError::new(
                FIELD,
                "give radius (a steady curve, with cant) or sections (a layout)",
            )),
        }
    }

    /// A steady curve of `radius` with the description's cant.
    fn steady_curve(
        &mut self,
        spec: &CurveSpec,
        radius: &Quantity,
        base: f64,
    ) -> Result<Curve, FieldError> {
        if spec.start.is_some() {
            return Err(FieldError::new(
                format!("{FIELD}.start"),
                "a steady curve has no start; start places the vehicle on a layout of sections",
            ));
        }
        let radius = self.checked(radius, format!("{FIELD}.radius"), Requirement::NonZero)?;
        let cant = spec.cant.clone().unwrap_or(Quantity::Number(0.0));
        let cant = self.checked(&cant, format!("{FIELD}.cant"), Requirement::Below(base))?;
        Ok(Curve::Steady { radius, cant, base })
    }

    /// Every element between two bodies has its two ends at the same place
    /// along the vehicle, at the description's numbers `values` (the
    /// default parameters).
    pub(super) fn element_ends_meet(&self, values: &[f64]) -> Result<(), FieldError> {
        let bodies = &self.bodies;
        for (k, element) in self.elements.iter().enumerate() {
            let [Some(a), Some(b)] = element.bodies else {
                continue;
            };
            let [pa, pb] = element.points_at(values);
            // A linked body's centre of gravity is at its link point.
            let x_of = |b: usize| match &bodies[b].link {
                Some(link) => bodies[link.host].x + link.point[0],
                None => bodies[b].x,
            };
            let along = (x_of(a) + pa[0]) - (x_of(b) + pb[0]);
            if along.abs() > 1e-6 {
                return Err(FieldError::new(
                    "model.suspension",
                    format!(
                        "element '{}' (element {k} as generated): in a curve its two ends must be at the same place along the vehicle, but body '{}' at x = {} m with at = {:?} and body '{}' at x = {} m with at2 = {:?} put them {along:.4} m apart; give the bodies' x (model.bodies[].x) so that x + at[0] = x2 + at2[0]",
                        element.name,
                        bodies[a].name,
                        bodies[a].x,
                        pa,
                        bodies[b].name,
                        bodies[b].x,
                        pb,
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The sections of a layout: each section's end values, transitions
/// taking their neighbours'.
fn layout_sections(sections: &[SectionSpec], base: f64) -> Result<Vec<Section>, FieldError> {
    let mut ends: Vec<Option<(f64, f64)>> = Vec::new();
    for (k, section) in sections.iter().enumerate() {
        let key = format!("{FIELD}.sections[{k}]");
        if section.transition {
            if section.radius.is_some() || section.cant.is_some() {
                return Err(FieldError::new(
                    key,
                    "a transition takes its curvature and cant from the sections on either side; remove radius and cant",
                ));
            }
            ends.push(None);
            continue;
        }
        let curvature = match section.radius {
            None => 0.0,
            Some(r) if r.is_finite() && r != 0.0 => 1.0 / r,
            Some(r) => {
                return Err(FieldError::new(
                    format!("{key}.radius"),
                    format!(
                        "{r} m is not a radius (finite, not zero; leave it out for straight track)"
                    ),
                ))
            }
        };
        let cant = section.cant.unwrap_or(0.0);
        if !(cant.is_finite() && cant.abs() < base) {
            return Err(FieldError::new(
                format!("{key}.cant"),
                format!("{cant} m is not a cant smaller in size than the base {base} m"),
            ));
        }
        ends.push(Some((curvature, cant)));
    }
    let mut built = Vec::new();
    for (k, section) in sections.iter().enumerate() {
        let (from, to) = match ends[k] {
            Some(end) => (end, end),
            None => {
                let before = k.checked_sub(1).and_then(|j| ends[j]);
                let after = ends.get(k + 1).copied().flatten();
                match (before, after) {
                    (Some(b), Some(a)) => (b, a),
                    _ => {
                        return Err(FieldError::new(
                            format!("{FIELD}.sections[{k}]"),
                            "a transition needs a straight or a curve on both sides",
                        ))
                    }
                }
            }
        };
        built.push(Section {
            length: section.length,
            curvature: [from.0, to.0],
            cant: [from.1, to.1],
        });
    }
    Ok(built)
}
