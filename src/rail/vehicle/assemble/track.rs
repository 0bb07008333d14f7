//! The track under the vehicle: rigid, the moving track of thesis §7.1 (a
//! body under each wheelset on springs and dampers to the ground, eq.
//! 7.1), or rails as beams on discrete sleepers (§7.2, eqs. 7.2–7.7).

use super::{Assembly, Requirement};
use crate::field::FieldError;
use crate::rail::beam_track::{BallastSection, BeamTrack};
use crate::rail::vehicle::spec::{
    BallastSectionSpec, BeamTrackSpec, MovingTrackSpec, Quantity, TrackSpec,
};
use crate::rail::vehicle::{BeamRails, Body, Contact, Dof, Element, DOF_SLOTS};

const FIELD: &str = "model.track";

/// Quantity ids of the moving track under each wheelset: its mass and, per
/// direction x, y, z, its stiffness and damping to the ground.
struct TrackSupport {
    mass: usize,
    stiffness: [Option<usize>; 3],
    damping: [Option<usize>; 3],
}

impl Assembly<'_> {
    /// The moving track's bodies and their supports; per body, the index
    /// of the track body under it (wheelsets only; empty of any on other
    /// tracks).
    pub(super) fn moving_track(
        &mut self,
        spec: &TrackSpec,
        contact: &Contact,
    ) -> Result<Vec<Option<usize>>, FieldError> {
        let mut rails = vec![None; self.bodies.len()];
        let TrackSpec::Moving(track) = spec else {
            return Ok(rails);
        };
        // Only an elastic contact has vertical dynamics for the track to take.
        let vertical = matches!(contact, Contact::Table(t) if t.normal.is_some());
        let support = self.moving_track_support(track, vertical)?;
        for w in 0..self.bodies.len() {
            if !self.bodies[w].is_wheelset {
                continue;
            }
            let name = format!("{}_track", self.bodies[w].name);
            let mut states = [None; DOF_SLOTS];
            for (dof, wanted) in [(Dof::Lateral, true), (Dof::Vertical, vertical)] {
                if wanted {
                    states[dof.slot()] = Some(self.state_names.len());
                    self.state_names.push(format!("{name}.{}", dof.name()));
                    self.state_names.push(format!("{name}.{}_dot", dof.name()));
                }
            }
            rails[w] = Some(self.bodies.len());
            let x = self.bodies[w].x;
            self.bodies.push(Body {
                name: name.clone(),
                is_wheelset: false,
                mass: support.mass,
                inertia: [None; 3],
                states,
                link: None,
                x,
                is_track: true,
                wheel_load: None,
            });
            rails.push(None);
            let centre = self
                .quantities
                .add(&Quantity::Number(0.0), &format!("{FIELD}.{name}_support"))?;
            self.mirror_pairs
                .push((self.elements.len(), self.elements.len()));
            self.elements.push(Element {
                name: format!("{name}_support"),
                bodies: [Some(self.bodies.len() - 1), None],
                points: [[centre; 3]; 2],
                stiffness: support.stiffness,
                damping: support.damping,
                series: [None; 3],
            });
        }
        Ok(rails)
    }

    /// The moving track's mass, stiffness and damping ids (y, and z with
    /// `vertical`), checked.
    fn moving_track_support(
        &mut self,
        track: &MovingTrackSpec,
        vertical: bool,
    ) -> Result<TrackSupport, FieldError> {
        if track.stiffness.x.is_some() || track.damping.x.is_some() {
            return Err(FieldError::new(
                format!("{FIELD}.stiffness"),
                "the track moves laterally (y) and vertically (z) only; remove x",
            ));
        }
        let mass = self.checked(&track.mass, format!("{FIELD}.mass"), Requirement::Positive)?;
        let mut stiffness = [None; 3];
        let mut damping = [None; 3];
        for (d, axis) in [(1usize, "y"), (2, "z")] {
            if d == 2 && !vertical {
                continue;
            }
            let (k, c) = if d == 1 {
                (&track.stiffness.y, &track.damping.y)
            } else {
                (&track.stiffness.z, &track.damping.z)
            };
            let key = format!("{FIELD}.stiffness.{axis}");
            let Some(k) = k else {
                return Err(FieldError::new(
                    key,
                    "the moving track needs a stiffness to the ground in this direction",
                ));
            };
            stiffness[d] = Some(self.checked(k, key, Requirement::Positive)?);
            let key = format!("{FIELD}.damping.{axis}");
            damping[d] = self.quantities.optional(c, &key)?;
            if let Some(id) = damping[d] {
                self.checks.push((id, key, Requirement::NonNegative));
            }
        }
        if !vertical && (track.stiffness.z.is_some() || track.damping.z.is_some()) {
            return Err(FieldError::new(
                format!("{FIELD}.stiffness.z"),
                "without elastic normal contact (\"normal\" in a table contact) the track moves laterally only; remove z",
            ));
        }
        Ok(TrackSupport {
            mass,
            stiffness,
            damping,
        })
    }

    /// Rails as beams: their modal states and the sleepers' after the
    /// vehicle's, lateral and/or vertical. `None` on other tracks.
    pub(super) fn beam_track(
        &mut self,
        spec: &TrackSpec,
        contact: &Contact,
    ) -> Result<Option<BeamRails>, FieldError> {
        let TrackSpec::Beam(track) = spec else {
            return Ok(None);
        };
        if !matches!(contact, Contact::Table(_)) {
            return Err(FieldError::new(
                FIELD,
                "the beam track needs the table contact: the conical contact does not resolve the two wheels' forces",
            ));
        }
        if !track.start.is_finite() {
            return Err(FieldError::new(format!("{FIELD}.start"), "must be finite"));
        }
        let lateral = match lateral_numbers(track)? {
            None => None,
            Some(numbers) => {
                let prepared = prepare(&numbers, FIELD)?;
                let first = self.state_names.len();
                beam_state_names(&mut self.state_names, &numbers, "q", "y");
                Some((prepared, first))
            }
        };
        let vertical = match &track.vertical {
            None => None,
            Some(v) => {
                let key = format!("{FIELD}.vertical");
                if !matches!(contact, Contact::Table(t) if t.normal.is_some()) {
                    return Err(FieldError::new(
                        key,
                        "vertical rail beams need the elastic normal contact (\"normal\" in the table contact): with quasi-static normal forces nothing moves vertically",
                    ));
                }
                let numbers = BeamTrack {
                    bending_stiffness: v.bending_stiffness,
                    pad_stiffness: v.pad.stiffness,
                    pad_damping: v.pad.damping,
                    ballast_stiffness: v.ballast.stiffness,
                    ballast_damping: v.ballast.damping,
                    ballast_sections: sections(&v.ballast_sections, v.ballast.damping),
                    ..shared_numbers(track)
                };
                let prepared = prepare(&numbers, &key)?;
                let first = self.state_names.len();
                beam_state_names(&mut self.state_names, &numbers, "w", "z");
                Some((prepared, first))
            }
        };
        if lateral.is_none() && vertical.is_none() {
            return Err(FieldError::new(
                FIELD,
                "no beams: give the lateral beams' bending_stiffness, pad and ballast, or vertical",
            ));
        }
        let mut probes: Vec<(String, f64)> = Vec::new();
        for (k, probe) in track.probes.iter().enumerate() {
            let key = format!("{FIELD}.probes[{k}]");
            if !(probe.x > 0.0 && probe.x < track.length) {
                return Err(FieldError::new(
                    format!("{key}.x"),
                    format!(
                        "{} m is not on the modelled track (0 to {} m)",
                        probe.x, track.length
                    ),
                ));
            }
            let taken = probes.iter().any(|(name, _)| name == &probe.name)
                || self.bodies.iter().any(|b| b.name == probe.name);
            if probe.name.is_empty() || probe.name.contains('.') || taken {
                return Err(FieldError::new(
                    format!("{key}.name"),
                    format!(
                        "'{}' must be a new name without dots (it prefixes the outputs)",
                        probe.name
                    ),
                ));
            }
            probes.push((probe.name.clone(), probe.x));
        }
        Ok(Some(BeamRails {
            length: track.length,
            lateral,
            vertical,
            start: track.start,
            probes,
        }))
    }
}

/// The numbers both directions share (length, modes, rail mass, sleepers),
/// with no stiffness of their own.
fn shared_numbers(track: &BeamTrackSpec) -> BeamTrack {
    BeamTrack {
        length: track.length,
        modes: track.modes,
        bending_stiffness: 0.0,
        mass_per_length: track.mass_per_length,
        sleeper_spacing: track.sleeper_spacing,
        pad_stiffness: 0.0,
        pad_damping: 0.0,
        sleeper_mass: track.sleeper_mass,
        ballast_stiffness: 0.0,
        ballast_damping: 0.0,
        ballast_sections: Vec::new(),
    }
}

/// The lateral beam track's numbers from the description; `None` when the
/// rails are rigid laterally (none of `bending_stiffness`, `pad`,
/// `ballast` given).
fn lateral_numbers(track: &BeamTrackSpec) -> Result<Option<BeamTrack>, FieldError> {
    match (&track.bending_stiffness, &track.pad, &track.ballast) {
        (Some(bending_stiffness), Some(pad), Some(ballast)) => Ok(Some(BeamTrack {
            bending_stiffness: *bending_stiffness,
            pad_stiffness: pad.stiffness,
            pad_damping: pad.damping,
            ballast_stiffness: ballast.stiffness,
            ballast_damping: ballast.damping,
            ballast_sections: sections(&track.ballast_sections, ballast.damping),
            ..shared_numbers(track)
        })),
        (None, None, None) if track.ballast_sections.is_empty() => Ok(None),
        _ => {
            let missing = [
                ("bending_stiffness", track.bending_stiffness.is_none()),
                ("pad", track.pad.is_none()),
                ("ballast", track.ballast.is_none()),
            ]
            .into_iter()
            .find(|(_, missing)| *missing)
            .map_or("ballast", |(name, _)| name);
            Err(FieldError::new(
                format!("{FIELD}.{missing}"),
                "the lateral beams need bending_stiffness, pad and ballast (ballast_sections need ballast too); leave all out for rails rigid laterally",
            ))
        }
    }
}

/// The ballast sections, damping defaulting to the track's own.
fn sections(specs: &[BallastSectionSpec], damping: f64) -> Vec<BallastSection> {
    specs
        .iter()
        .map(|s| BallastSection {
            from: s.from,
            to: s.to,
            stiffness: s.stiffness,
            damping: s.damping.unwrap_or(damping),
        })
        .collect()
}

/// The prepared beam track, its errors at `field.KEY`.
fn prepare(
    numbers: &BeamTrack,
    field: &str,
) -> Result<crate::rail::beam_track::PreparedBeamTrack, FieldError> {
    numbers
        .prepare()
        .map_err(|(key, message)| FieldError::new(format!("{field}.{key}"), message))
}

/// The beam track's state names: `rail_r.Q1 …`, their `_dot`s, the same
/// for `rail_l`, then `sleeperI.Y` and `sleeperI.Y_dot`.
fn beam_state_names(names: &mut Vec<String>, numbers: &BeamTrack, q: &str, y: &str) {
    for rail in ["rail_r", "rail_l"] {
        for suffix in ["", "_dot"] {
            for n in 1..=numbers.modes {
                names.push(format!("{rail}.{q}{n}{suffix}"));
            }
        }
    }
    for i in 1..=numbers.sleepers() {
        names.push(format!("sleeper{i}.{y}"));
        names.push(format!("sleeper{i}.{y}_dot"));
    }
}
