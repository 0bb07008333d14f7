//! The suspension: linear springs and dampers between bodies or to the
//! track (thesis eqs. 2.6–2.8), dampers in series with a spring (eqs.
//! 2.10–2.11, a node state each), mirrored pairs.

use super::{Assembly, Requirement};
use crate::field::FieldError;
use crate::rail::vehicle::spec::{ElementSpec, Quantity};
use crate::rail::vehicle::Element;

const AXES: [&str; 3] = ["x", "y", "z"];

impl Assembly<'_> {
    /// Every element of the description, mirrored ones as a pair.
    pub(super) fn suspension(&mut self, specs: &[ElementSpec]) -> Result<(), FieldError> {
        for (k, element) in specs.iter().enumerate() {
            self.element(element, &format!("model.suspension[{k}]"))?;
        }
        for (k, a) in self.elements.iter().enumerate() {
            if self.elements[..k].iter().any(|b| b.name == a.name) {
                return Err(FieldError::new(
                    "model.suspension",
                    format!("two elements are named '{}'", a.name),
                ));
            }
        }
        Ok(())
    }

    /// The body at an end of an element: `None` for the track.
    fn end(&self, name: &str, field: &str) -> Result<Option<usize>, FieldError> {
        if name == "track" {
            return Ok(None);
        }
        self.body_index(name, field, ", or track").map(Some)
    }

    /// The index of the body `name`, or an error at `field` that lists the
    /// bodies (and `others`, the other names allowed there).
    pub(super) fn body_index(
        &self,
        name: &str,
        field: &str,
        others: &str,
    ) -> Result<usize, FieldError> {
        self.bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.bodies.iter().map(|b| b.name.as_str()).collect();
                FieldError::new(
                    field,
                    format!(
                        "unknown body '{name}' (bodies: {}{others})",
                        names.join(", ")
                    ),
                )
            })
    }

    /// Both ends of an element as written (`side` "_r") or mirrored ("_l"):
    /// a mirrored pair's base name resolves to NAME_r or NAME_l.
    fn ends(
        &self,
        element: &ElementSpec,
        field: &str,
        side: &str,
    ) -> Result<[Option<usize>; 2], FieldError> {
        let mut ends = [None; 2];
        for e in 0..2 {
            let name = &element.between[e];
            let key = format!("{field}.between[{e}]");
            ends[e] = if self.mirrored_names.contains(name) {
                if !element.mirror {
                    return Err(FieldError::new(
                        key,
                        format!("'{name}' is a mirrored pair: name {name}_r or {name}_l, or mirror the element"),
                    ));
                }
                self.end(&format!("{name}{side}"), &key)?
            } else {
                self.end(name, &key)?
            };
        }
        Ok(ends)
    }

    /// The stiffness, damping and series stiffness ids of an element, with
    /// their checks.
    fn element_quantities(
        &mut self,
        element: &ElementSpec,
        field: &str,
    ) -> Result<[[Option<usize>; 3]; 3], FieldError> {
        let q = &mut self.quantities;
        let stiffness = q.directions(&element.stiffness, &format!("{field}.stiffness"))?;
        let damping = q.directions(&element.damping, &format!("{field}.damping"))?;
        let series = q.directions(
            &element.series_stiffness,
            &format!("{field}.series_stiffness"),
        )?;
        for (d, id) in series.iter().enumerate() {
            let axis = AXES[d];
            if let Some(id) = id {
                let damper = damping[d].ok_or_else(|| {
                    FieldError::new(
                        format!("{field}.series_stiffness.{axis}"),
                        format!("a series stiffness needs a damper in {axis} (damping.{axis})"),
                    )
                })?;
                let checks = &mut self.checks;
                checks.push((
                    *id,
                    format!("{field}.series_stiffness.{axis}"),
                    Requirement::Positive,
                ));
                checks.push((
                    damper,
                    format!("{field}.damping.{axis}"),
                    Requirement::Positive,
                ));
            }
        }
        for (ids, what) in [(&stiffness, "stiffness"), (&damping, "damping")] {
            for (d, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    self.checks.push((
                        *id,
                        format!("{field}.{what}.{}", AXES[d]),
                        Requirement::NonNegative,
                    ));
                }
            }
        }
        Ok([stiffness, damping, series])
    }

    /// Node states of dampers in series with a spring, for the element
    /// `name`.
    fn series_states(
        &mut self,
        name: &str,
        series: &[Option<usize>; 3],
    ) -> [Option<(usize, usize)>; 3] {
        let mut nodes = [None; 3];
        for (d, id) in series.iter().enumerate() {
            if let Some(id) = id {
                nodes[d] = Some((*id, self.state_names.len()));
                self.state_names.push(format!("{name}.w_{}", AXES[d]));
            }
        }
        nodes
    }

    /// The quantity ids of an attachment point at `field`; `mirrored`
    /// takes y → −y.
    fn point(
        &mut self,
        point: &[Quantity; 3],
        field: &str,
        mirrored: bool,
    ) -> Result<[usize; 3], FieldError> {
        let mut ids = [0; 3];
        for (c, (id, coordinate)) in ids.iter_mut().zip(point).enumerate() {
            let key = format!("{field}[{c}]");
            *id = if mirrored && c == 1 {
                self.quantities.add_negated(coordinate, &key)?
            } else {
                self.quantities.add(coordinate, &key)?
            };
        }
        Ok(ids)
    }

    /// One element of the description at `field`.
    fn element(&mut self, element: &ElementSpec, field: &str) -> Result<(), FieldError> {
        let ends = self.ends(element, field, "_r")?;
        let mirror_ends = self.ends(element, field, "_l")?;
        if ends[0] == ends[1] {
            return Err(FieldError::new(
                format!("{field}.between"),
                "an element must join two different bodies",
            ));
        }
        let [stiffness, damping, series] = self.element_quantities(element, field)?;
        let at = &element.at;
        let (at2, at2_field) = match &element.at2 {
            Some(at2) => (at2, format!("{field}.at2")),
            None => (at, format!("{field}.at")),
        };
        let written = [
            self.point(at, &format!("{field}.at"), false)?,
            self.point(at2, &at2_field, false)?,
        ];
        if element.mirror {
            let first = self.elements.len();
            let mirrored = [
                self.point(at, &format!("{field}.at"), true)?,
                self.point(at2, &at2_field, true)?,
            ];
            for (suffix, points, ends) in [("_r", written, ends), ("_l", mirrored, mirror_ends)] {
                let name = format!("{}{suffix}", element.name);
                let series = self.series_states(&name, &series);
                self.elements.push(Element {
                    name,
                    bodies: ends,
                    points,
                    stiffness,
                    damping,
                    series,
                });
            }
            self.mirror_pairs.push((first, first + 1));
        } else {
            // An element off the centre plane without its mirror breaks the
            // left/right symmetry, and so does one on a body of a mirrored
            // pair (its image would join the partner).
            // A y given by an expression may be off it at other parameters.
            let on_centre = |p: &[Quantity; 3]| p[1] == Quantity::Number(0.0);
            self.symmetric &= on_centre(at) && on_centre(at2);
            self.symmetric &= ends.iter().flatten().all(|&b| self.partners[b].is_none());
            let series = self.series_states(&element.name, &series);
            self.mirror_pairs
                .push((self.elements.len(), self.elements.len()));
            self.elements.push(Element {
                name: element.name.clone(),
                bodies: ends,
                points: written,
                stiffness,
                damping,
                series,
            });
        }
        Ok(())
    }
}
