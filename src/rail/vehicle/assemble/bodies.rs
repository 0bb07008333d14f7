//! The bodies: mirrored pairs made, names and degrees of freedom checked,
//! the state layout (`BODY.y`, `BODY.y_dot`, …) and the links to hosts
//! (thesis §2.4.2.2).

use super::{Assembly, Requirement};
use crate::field::FieldError;
use crate::rail::vehicle::spec::{BodyKind, BodySpec};
use crate::rail::vehicle::{Body, Dof, Link, DOF_SLOTS};

impl Assembly<'_> {
    /// Every body of the description, mirrored pairs as two.
    pub(super) fn bodies(&mut self, specs: &[BodySpec]) -> Result<(), FieldError> {
        if specs.is_empty() {
            return Err(FieldError::new(
                "model.bodies",
                "the vehicle needs at least one body",
            ));
        }
        let made = self.mirrored_bodies(specs)?;
        // Each made body's mirror partner.
        self.partners = (0..made.len())
            .map(|b| {
                let (k, _) = made[b];
                made.iter()
                    .enumerate()
                    .position(|(c, (j, _))| c != b && *j == k)
            })
            .collect();
        for (b, (k, body)) in made.iter().enumerate() {
            let field = format!("model.bodies[{k}]");
            if body.name.trim().is_empty() || body.name == "track" || body.name.contains('.') {
                return Err(FieldError::new(
                    format!("{field}.name"),
                    format!(
                        "'{}' cannot name a body (empty, 'track' or containing '.')",
                        body.name
                    ),
                ));
            }
            if made[..b].iter().any(|(_, other)| other.name == body.name) {
                return Err(FieldError::new(
                    format!("{field}.name"),
                    format!("a second body named '{}'", body.name),
                ));
            }
            let body = self.body(body, &field)?;
            self.bodies.push(body);
        }
        for (b, (k, body)) in made.iter().enumerate() {
            if let Some(link) = &body.link {
                let host = link_host(&made, b, body, &format!("model.bodies[{k}].link"))?;
                // A linked body off the centre plane needs its mirror partner.
                self.symmetric &= link.at[1] == 0.0 || self.partners[b].is_some();
                self.bodies[b].link = Some(Link {
                    host,
                    point: link.at,
                });
            }
        }
        Ok(())
    }

    /// Mirrored bodies become a pair (`_r` as written, `_l` at −y); each
    /// made body keeps the index of the description it came from, for the
    /// error messages' field paths.
    fn mirrored_bodies(
        &mut self,
        specs: &[BodySpec],
    ) -> Result<Vec<(usize, BodySpec)>, FieldError> {
        let mut made = Vec::new();
        for (k, body) in specs.iter().enumerate() {
            if !body.mirror {
                made.push((k, body.clone()));
                continue;
            }
            let off_centre = body.link.as_ref().is_some_and(|l| l.at[1] != 0.0);
            if !off_centre {
                return Err(FieldError::new(
                    format!("model.bodies[{k}].mirror"),
                    "only a body linked off the centre line (link.at with y not 0) has a mirror image",
                ));
            }
            self.mirrored_names.push(body.name.clone());
            let mut right = body.clone();
            right.name = format!("{}_r", body.name);
            let mut left = body.clone();
            left.name = format!("{}_l", body.name);
            if let Some(link) = &mut left.link {
                link.at[1] = -link.at[1];
            }
            made.push((k, right));
            made.push((k, left));
        }
        Ok(made)
    }

    /// One body at `field`: its degrees of freedom, mass and inertia, its
    /// states appended to the layout.
    fn body(&mut self, body: &BodySpec, field: &str) -> Result<Body, FieldError> {
        let dofs = degrees_of_freedom(body, field)?;
        let mass = self.checked(&body.mass, format!("{field}.mass"), Requirement::Positive)?;
        let inertia = [
            self.quantities
                .optional(&body.inertia.x, &format!("{field}.inertia.x"))?,
            self.quantities
                .optional(&body.inertia.y, &format!("{field}.inertia.y"))?,
            self.quantities
                .optional(&body.inertia.z, &format!("{field}.inertia.z"))?,
        ];
        for (dof, axis, k) in [
            (Dof::Roll, "x", 0),
            (Dof::Spin, "y", 1),
            (Dof::Pitch, "y", 1),
            (Dof::Yaw, "z", 2),
        ] {
            if dofs.contains(&dof) {
                let inertia_field = format!("{field}.inertia.{axis}");
                let id = inertia[k].ok_or_else(|| {
                    FieldError::new(
                        &inertia_field,
                        format!("needed for the {} degree of freedom", dof.name()),
                    )
                })?;
                self.checks.push((id, inertia_field, Requirement::Positive));
            }
        }
        let mut states = [None; DOF_SLOTS];
        for dof in [
            Dof::Lateral,
            Dof::Vertical,
            Dof::Roll,
            Dof::Yaw,
            Dof::Spin,
            Dof::Pitch,
        ] {
            if dofs.contains(&dof) {
                states[dof.slot()] = Some(self.state_names.len());
                self.state_names
                    .push(format!("{}.{}", body.name, dof.name()));
                if dof != Dof::Spin {
                    self.state_names
                        .push(format!("{}.{}_dot", body.name, dof.name()));
                }
            }
        }
        let x = body.x.unwrap_or(0.0);
        if !x.is_finite() {
            return Err(FieldError::new(
                format!("{field}.x"),
                format!("{x} is not a finite position"),
            ));
        }
        if body.link.is_some() && body.x.is_some() {
            return Err(FieldError::new(
                format!("{field}.x"),
                "a linked body is where its link point is; remove x",
            ));
        }
        let wheel_load = match (&body.wheel_load, body.kind) {
            (None, _) => None,
            (Some(load), BodyKind::Wheelset) => {
                Some(self.checked(load, format!("{field}.wheel_load"), Requirement::Positive)?)
            }
            (Some(_), _) => {
                return Err(FieldError::new(
                    format!("{field}.wheel_load"),
                    "only a wheelset has a wheel load",
                ))
            }
        };
        Ok(Body {
            name: body.name.clone(),
            is_wheelset: body.kind == BodyKind::Wheelset,
            mass,
            inertia,
            states,
            link: None,
            x,
            is_track: false,
            wheel_load,
        })
    }
}

/// The degrees of freedom of `body` (default y and ψ, none for a linked
/// body), checked.
fn degrees_of_freedom(body: &BodySpec, field: &str) -> Result<Vec<Dof>, FieldError> {
    let names = body.dofs.clone().unwrap_or_else(|| {
        if body.link.is_some() {
            Vec::new()
        } else {
            vec!["y".into(), "psi".into()]
        }
    });
    let mut dofs = Vec::new();
    for name in &names {
        let dof = Dof::from_name(name).ok_or_else(|| {
            FieldError::new(
                format!("{field}.dofs"),
                format!("'{name}' is not a degree of freedom (y, z, phi, psi, theta, chi)"),
            )
        })?;
        if dof == Dof::Spin && body.kind != BodyKind::Wheelset {
            return Err(FieldError::new(
                format!("{field}.dofs"),
                "theta (the spin perturbation) exists only for wheelsets",
            ));
        }
        if dof == Dof::Pitch && body.kind == BodyKind::Wheelset {
            return Err(FieldError::new(
                format!("{field}.dofs"),
                "chi (pitch) is for frames and car bodies: a wheelset's rotation about its axle is the spin perturbation theta",
            ));
        }
        if dofs.contains(&dof) {
            return Err(FieldError::new(
                format!("{field}.dofs"),
                format!("'{name}' is listed twice"),
            ));
        }
        if body.link.is_some() && matches!(dof, Dof::Lateral | Dof::Vertical | Dof::Spin) {
            return Err(FieldError::new(
                format!("{field}.dofs"),
                format!(
                    "'{name}': a linked body moves with its link point and keeps only its rotations phi, psi, chi"
                ),
            ));
        }
        dofs.push(dof);
    }
    Ok(dofs)
}

/// The host of made body `b`, whose description links it; checked.
fn link_host(
    made: &[(usize, BodySpec)],
    b: usize,
    body: &BodySpec,
    field: &str,
) -> Result<usize, FieldError> {
    let link = body.link.as_ref().expect("a linked body");
    if body.kind == BodyKind::Wheelset {
        return Err(FieldError::new(
            field,
            "a wheelset cannot be linked: its lateral motion is what the contact needs",
        ));
    }
    let host = made
        .iter()
        .position(|(_, h)| h.name == link.to)
        .ok_or_else(|| {
            FieldError::new(format!("{field}.to"), format!("unknown body '{}'", link.to))
        })?;
    if host == b {
        return Err(FieldError::new(
            format!("{field}.to"),
            "a body cannot be linked to itself",
        ));
    }
    if made[host].1.link.is_some() {
        return Err(FieldError::new(
            format!("{field}.to"),
            format!(
                "'{}' is itself linked; link to the body that carries it",
                link.to
            ),
        ));
    }
    if !link.at.iter().all(|v| v.is_finite()) {
        return Err(FieldError::new(
            format!("{field}.at"),
            "the link point must be finite",
        ));
    }
    Ok(host)
}
