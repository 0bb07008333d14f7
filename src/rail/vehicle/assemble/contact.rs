//! The wheel/rail contact of every wheelset: conical wheels on knife-edge
//! rails, or a table from real profiles ([`super::tables`]) with
//! quasi-static or elastic normal contact.

use super::{defaults, Assembly, Requirement};
use crate::field::FieldError;
use crate::rail::vehicle::conical::ConicalContact;
use crate::rail::vehicle::spec::{ConicalSpec, ContactSpec, NormalLawSpec, Quantity, TableSpec};
use crate::rail::vehicle::table_contact::NormalLaw;
use crate::rail::vehicle::{Body, Contact, Dof, VehicleFiles};

const FIELD: &str = "model.contact";

impl Assembly<'_> {
    /// The contact of the description.
    pub(super) fn contact(
        &mut self,
        spec: &ContactSpec,
        files: &mut VehicleFiles,
    ) -> Result<Contact, FieldError> {
        Ok(match spec {
            ContactSpec::Conical(c) => {
                if c.saturation.is_none() {
                    if let Some(body) = self.bodies.iter().find(|b| b.wheel_load.is_some()) {
                        return Err(FieldError::new(
                            "model.bodies",
                            format!(
                                "wheelset '{}' has a wheel_load, which only a table contact or \
                                 a saturated conical contact uses",
                                body.name
                            ),
                        ));
                    }
                }
                Contact::Conical(self.conical(c)?)
            }
            ContactSpec::Table(t) => {
                let normal = self.normal_law(t)?;
                let wheel_load = self.checked(
                    &t.wheel_load,
                    format!("{FIELD}.wheel_load"),
                    Requirement::Positive,
                )?;
                let friction = self.checked(
                    &t.friction,
                    format!("{FIELD}.friction"),
                    Requirement::Positive,
                )?;
                let factors = t.creep_factors.clone().unwrap_or_default();
                let one = Quantity::Number(1.0);
                let mut creep_factors = [0; 3];
                for (slot, (name, factor)) in creep_factors.iter_mut().zip([
                    ("longitudinal", &factors.longitudinal),
                    ("lateral", &factors.lateral),
                    ("spin", &factors.spin),
                ]) {
                    *slot = self.checked(
                        factor.as_ref().unwrap_or(&one),
                        format!("{FIELD}.creep_factors.{name}"),
                        Requirement::Positive,
                    )?;
                }
                Contact::Table(Box::new(super::tables::table_contact(
                    t,
                    files,
                    super::tables::Quantities {
                        wheel_load,
                        friction,
                        creep_factors,
                    },
                    normal,
                )?))
            }
        })
    }

    /// A vehicle needs a wheelset on the track.
    pub(super) fn wheelsets_present(&self) -> Result<(), FieldError> {
        if self.bodies.iter().any(|b| b.is_wheelset) {
            return Ok(());
        }
        Err(FieldError::new(
            "model.bodies",
            "the vehicle has no wheelset, so nothing touches the track",
        ))
    }

    fn conical(&mut self, c: &ConicalSpec) -> Result<ConicalContact, FieldError> {
        let mut id = |q: &Quantity, name: &str, requirement: Requirement| {
            self.checked(q, format!("{FIELD}.{name}"), requirement)
        };
        let conicity = id(&c.conicity, "conicity", Requirement::NonNegative)?;
        let rolling_radius = id(&c.rolling_radius, "rolling_radius", Requirement::Positive)?;
        let half_gauge = id(&c.half_gauge, "half_gauge", Requirement::Positive)?;
        let f11 = id(&c.f11, "f11", Requirement::NonNegative)?;
        let f22 = id(&c.f22, "f22", Requirement::NonNegative)?;
        let saturation = match &c.saturation {
            Some(s) => Some((
                id(&s.friction, "saturation.friction", Requirement::Positive)?,
                id(
                    &s.wheel_load,
                    "saturation.wheel_load",
                    Requirement::Positive,
                )?,
            )),
            None => None,
        };
        let smoothing = Quantity::Number(defaults::FLANGE_SMOOTHING);
        let flange = match &c.flange {
            Some(f) => Some((
                id(&f.clearance, "flange.clearance", Requirement::NonNegative)?,
                id(&f.stiffness, "flange.stiffness", Requirement::NonNegative)?,
                id(
                    f.smoothing.as_ref().unwrap_or(&smoothing),
                    "flange.smoothing",
                    Requirement::NonNegative,
                )?,
            )),
            None => None,
        };
        lateral_wheelsets_only(
            &self.bodies,
            "conical contact holds z and phi at the static position",
        )?;
        Ok(ConicalContact {
            conicity,
            rolling_radius,
            half_gauge,
            f11,
            f22,
            saturation,
            flange,
        })
    }

    /// The normal law of a table contact: `None` for quasi-static normal
    /// forces.
    fn normal_law(&mut self, t: &TableSpec) -> Result<Option<NormalLaw>, FieldError> {
        let Some(n) = &t.normal else {
            lateral_wheelsets_only(
                &self.bodies,
                "table contact without \"normal\" holds z and phi at the quasi-static position",
            )?;
            return Ok(None);
        };
        vertical_wheelsets_required(&self.bodies)?;
        Ok(Some(match n.law {
            NormalLawSpec::Constant => {
                let stiffness = n
                    .stiffness
                    .clone()
                    .unwrap_or(Quantity::Number(defaults::HERTZ_SPRING));
                let key = format!("{FIELD}.normal.stiffness");
                NormalLaw::Constant(self.checked(&stiffness, key, Requirement::Positive)?)
            }
            NormalLawSpec::Hertz => {
                if n.stiffness.is_some() {
                    return Err(FieldError::new(
                        format!("{FIELD}.normal.stiffness"),
                        "the hertz law takes its stiffness from the profiles; give a stiffness only with \"law\": \"constant\"",
                    ));
                }
                NormalLaw::Hertz
            }
        }))
    }
}

/// The contact models hold wheelsets' z and φ: refuse them as DOFs.
fn lateral_wheelsets_only(bodies: &[Body], why: &str) -> Result<(), FieldError> {
    for (k, body) in bodies.iter().enumerate() {
        let vertical =
            body.states[Dof::Vertical.slot()].is_some() || body.states[Dof::Roll.slot()].is_some();
        if body.is_wheelset && vertical {
            return Err(FieldError::new(
                format!("model.bodies[{k}].dofs"),
                format!("wheelset '{}': {why}; leave them out", body.name),
            ));
        }
    }
    Ok(())
}

/// Elastic contact makes wheelsets' z and φ degrees of freedom: require them.
fn vertical_wheelsets_required(bodies: &[Body]) -> Result<(), FieldError> {
    for (k, body) in bodies.iter().enumerate() {
        let vertical =
            body.states[Dof::Vertical.slot()].is_some() && body.states[Dof::Roll.slot()].is_some();
        if body.is_wheelset && !vertical {
            return Err(FieldError::new(
                format!("model.bodies[{k}].dofs"),
                format!(
                    "wheelset '{}': elastic normal contact (\"normal\") needs z and phi among its dofs",
                    body.name
                ),
            ));
        }
    }
    Ok(())
}
