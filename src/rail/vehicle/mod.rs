//! Railway vehicles as dynamical systems: rigid bodies with the degrees of
//! freedom of thesis table 2.1, linear suspension elements between them
//! (eqs. 2.6–2.8, appendix A), wheel/rail contact per wheelset, on a rigid
//! straight track — assembled from the description in a problem file into
//! a [`System`] the engine continues like any other.
//!
//! Coordinates (thesis §2.2): x forward, y to the right, z down; roll φ
//! about x (positive: the right side down), yaw ψ about z (positive: the
//! nose to the right). Displacements are measured from the static
//! equilibrium, so gravity and the preloads it causes cancel for linear
//! elements.

pub mod spec;

mod assemble;
mod conical;
mod contact_patch;
mod curving;
mod seating;
mod table_contact;
mod two_point;

pub use assemble::build_vehicle;

use crate::field::FieldError;
use crate::rail::profile::Profile;

use crate::dual::{Dual, Scalar, DIRECTIONS};
use crate::expr::tape::Tape;
use crate::numeric::difference;
use crate::rail::beam_track::RailLoad;
use crate::rail::irregularity::Irregularities;
use crate::system::{central_difference_jacobian, BoundSystem, Symmetry, System};
use faer::MatMut;

/// The data files a vehicle description names, read before assembly (by
/// `crate::models`, which knows where files are). A read error is kept and
/// reported when assembly reaches its field, so that the description's
/// cheaper checks come first, as they would if assembly read the files.
#[derive(Debug, Default)]
pub struct VehicleFiles {
    /// The table contact's wheel profile (`model.contact.wheel`).
    pub wheel: Option<Result<Profile, FieldError>>,
    /// The table contact's rail profile (`model.contact.rail`).
    pub rail: Option<Result<Profile, FieldError>>,
    /// The track irregularities (`model.irregularities.file`).
    pub irregularities: Option<Result<Irregularities, FieldError>>,
}

/// A degree of freedom of a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Lateral displacement y [m].
    Lateral,
    /// Vertical displacement z [m].
    Vertical,
    /// Roll angle φ [rad].
    Roll,
    /// Yaw angle ψ [rad].
    Yaw,
    /// Spin perturbation ϑ of a wheelset (eq. 2.1): first order.
    Spin,
    /// Pitch angle χ [rad] of a body other than a wheelset (the thesis
    /// neglects pitch, §2.1, except for the car bodies of §8.5).
    Pitch,
}

impl Dof {
    /// The name in problem files (`y`, `z`, `phi`, `psi`, `theta`, `chi`).
    pub fn name(self) -> &'static str {
        match self {
            Dof::Lateral => "y",
            Dof::Vertical => "z",
            Dof::Roll => "phi",
            Dof::Yaw => "psi",
            Dof::Spin => "theta",
            Dof::Pitch => "chi",
        }
    }

    /// The degree of freedom with that name.
    pub fn from_name(name: &str) -> Option<Dof> {
        Some(match name {
            "y" => Dof::Lateral,
            "z" => Dof::Vertical,
            "phi" => Dof::Roll,
            "psi" => Dof::Yaw,
            "theta" => Dof::Spin,
            "chi" => Dof::Pitch,
            _ => return None,
        })
    }

    const fn slot(self) -> usize {
        self as usize
    }

    /// Flipped by the left/right mirror.
    fn is_antisymmetric(self) -> bool {
        matches!(self, Dof::Lateral | Dof::Roll | Dof::Yaw)
    }
}

/// One body: which states hold its coordinates.
#[derive(Clone, Debug)]
pub(crate) struct Body {
    pub name: String,
    pub is_wheelset: bool,
    /// Quantity ids: mass, Ix, Iy, Iz.
    pub mass: usize,
    pub inertia: [Option<usize>; 3],
    /// For each DOF slot (y, z, φ, ψ, ϑ, χ): the index of its position
    /// state (velocity at +1; ϑ has only one), or None when locked.
    pub states: [Option<usize>; DOF_SLOTS],
    /// The host this body is linked to; `None`: a free body.
    pub link: Option<Link>,
    /// Longitudinal position of the centre of gravity in the vehicle [m].
    pub x: f64,
    /// The moving track's body under a wheelset (no curve loads: it does
    /// not travel).
    pub is_track: bool,
    /// A wheelset's own static wheel load (quantity id) [N]; `None`: the
    /// contact's.
    pub wheel_load: Option<usize>,
}

/// A linear spring–damper between two bodies (None: the track).
#[derive(Clone, Debug)]
pub(crate) struct Element {
    pub name: String,
    pub bodies: [Option<usize>; 2],
    /// Quantity ids of the attachment points (x, y, z) on each body.
    pub points: [[usize; 3]; 2],
    /// Quantity ids per direction x, y, z.
    pub stiffness: [Option<usize>; 3],
    pub damping: [Option<usize>; 3],
    /// Per direction: (series stiffness id, index of the node state `w`).
    pub series: [Option<(usize, usize)>; 3],
}

impl Element {
    /// The attachment points on its two ends [m], from the description's
    /// numbers `values`.
    pub fn points_at(&self, values: &[f64]) -> [[f64; 3]; 2] {
        self.points.map(|ids| ids.map(|id| values[id]))
    }
}

/// Generalised coordinates, velocities and forces of every body, by slot
/// (y, z, φ, ψ, ϑ), and in the last slot the longitudinal displacement of
/// the centre of gravity (non-zero only for a linked body off its host's
/// centre line) and the longitudinal force on it (which a linked body
/// passes to its host).
pub(crate) struct Motion {
    pub position: Vec<[f64; SLOTS]>,
    pub velocity: Vec<[f64; SLOTS]>,
    pub force: Vec<[f64; SLOTS]>,
}

/// Degree-of-freedom slots of a body ([`Dof`]: y, z, φ, ψ, ϑ, χ).
pub(crate) const DOF_SLOTS: usize = 6;
/// Slots of [`Motion`]: the six DOFs and the longitudinal one.
pub(crate) const SLOTS: usize = DOF_SLOTS + 1;
/// The longitudinal slot.
const LONGITUDINAL: usize = DOF_SLOTS;

/// A body linked to a host body (thesis §2.4.2.2): its centre of gravity
/// is held at a point of the host in all three directions, it rotates
/// freely about that point, and the link passes the forces on it to the
/// host (eq. 2.12, with the linked body's inertia).
#[derive(Clone, Debug)]
pub(crate) struct Link {
    pub host: usize,
    /// The link point on the host, from the host's centre of gravity [m].
    pub point: [f64; 3],
}

/// A railway vehicle assembled from its description.
pub struct RailwayVehicle {
    state_names: Vec<String>,
    parameter_names: Vec<String>,
    defaults: Vec<f64>,
    /// Every number of the description, as a function of the parameters.
    quantities: Tape,
    quantity_count: usize,
    speed: usize,
    bodies: Vec<Body>,
    /// Per body: other bodies are linked to it.
    hosts: Vec<bool>,
    elements: Vec<Element>,
    contact: Contact,
    /// Per body: for a wheelset on the moving track, the index of the track
    /// body under it.
    rails: Vec<Option<usize>>,
    /// Track irregularities and the vehicle's position at t = 0 [m].
    irregularities: Option<(Irregularities, f64)>,
    /// Curves and cant; None: straight, level track.
    curve: Option<curving::Curve>,
    /// Rails as beams on sleepers; None: rigid or moving track.
    beam: Option<BeamRails>,
    symmetry: Option<Symmetry>,
    /// Accelerometers: (name, body, point on the body [m]).
    sensors: Vec<Sensor>,
    /// Elements whose deflection is written as outputs.
    displacements: Vec<usize>,
    /// Where the right-hand side has kinks, for the integrators.
    breakpoints: Vec<crate::system::Breakpoints>,
}

/// An element's deflection [m], its rate [m/s] and, in a curve, the
/// second end's frame turned against the first's [rad].
struct Deflection {
    relative: [f64; 3],
    relative_velocity: [f64; 3],
    turn: Option<[f64; 3]>,
}

/// An accelerometer at a point of a free body.
#[derive(Clone, Debug)]
pub(crate) struct Sensor {
    pub name: String,
    pub body: usize,
    /// The point from the body's centre of gravity [m].
    pub at: [f64; 3],
}

/// The columns of each sensor's outputs.
const SENSOR_OUTPUTS: [&str; 2] = ["a_y", "a_z"];

/// The columns of each element's deflection outputs.
const DEFLECTION_OUTPUTS: [&str; 3] = ["dx", "dy", "dz"];

/// The beam track of a vehicle: the prepared beams per direction with
/// their first states, where along the track the vehicle's x = 0 is at
/// t = 0 [m], and the fixed points whose displacements are outputs.
#[derive(Clone, Debug)]
pub(crate) struct BeamRails {
    /// Length of the modelled track [m] (both directions').
    pub length: f64,
    /// The lateral beams and their first state, unless the rails are
    /// rigid laterally.
    pub lateral: Option<(crate::rail::beam_track::PreparedBeamTrack, usize)>,
    /// The vertical beams, if any, and their first state.
    pub vertical: Option<(crate::rail::beam_track::PreparedBeamTrack, usize)>,
    pub start: f64,
    /// Named points along the track [m] (outputs `NAME.rail_r_y`, ...).
    pub probes: Vec<(String, f64)>,
}

impl BeamRails {
    /// Where along the rails a body at `x` [m] in the vehicle is at time
    /// `t` [s] and speed `speed` [m/s]; `None` off the modelled length.
    fn position(&self, speed: f64, t: f64, x: f64) -> Option<f64> {
        let along = self.start + speed * t + x;
        (along > 0.0 && along < self.length).then_some(along)
    }

    /// The beam tracks with their first states: lateral (direction 0),
    /// then vertical (1), those that are modelled.
    fn directions(
        &self,
    ) -> impl Iterator<Item = (usize, &crate::rail::beam_track::PreparedBeamTrack, usize)> {
        [&self.lateral, &self.vertical]
            .into_iter()
            .enumerate()
            .filter_map(|(direction, beams)| {
                beams
                    .as_ref()
                    .map(|(track, first)| (direction, track, *first))
            })
    }

    /// The output columns of one wheelset or probe, in output order.
    fn columns(&self) -> Vec<&'static str> {
        let mut columns = Vec::new();
        if self.lateral.is_some() {
            columns.extend(["rail_r_y", "rail_l_y"]);
        }
        if self.vertical.is_some() {
            columns.extend(["rail_r_z", "rail_l_z"]);
        }
        columns
    }

    /// Each modelled direction's rail displacements (right, left) at
    /// `along` [m] (NaN off the track), in [`BeamRails::columns`] order.
    fn displacements_at(&self, x: &[f64], along: Option<f64>, out: &mut Vec<f64>) {
        for (_, track, first) in self.directions() {
            let states = &x[first..first + track.track.dimension()];
            for side in 0..2 {
                out.push(along.map_or(f64::NAN, |a| track.rail_at(states, side, a).0));
            }
        }
    }
}

/// Where the rails under a wheelset are, relative to their nominal
/// position: the moving track body plus the irregularities (eqs. 3.6,
/// 3.13, 3.15), per side (right, left); y to the right, z down [m, m/s].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RailPosition<T = f64> {
    pub lateral: [T; 2],
    pub vertical: [T; 2],
    pub lateral_velocity: [T; 2],
    pub vertical_velocity: [T; 2],
    /// Curvature 1/R of the track under the wheelset [1/m] (positive:
    /// curving right), for the creepages' curve terms (eqs. 3.14–3.16).
    pub curvature: f64,
}

/// The forces of one wheelset's contact: the generalised forces on the
/// wheelset (slots of [`Motion`]), the lateral and vertical force on
/// its track body (moving track; unused on rigid track) and, where the
/// contact resolves the two wheels (table contact), the lateral force on
/// each rail (right, left; beam track) [N, N m].
pub(crate) struct WheelsetForces<S> {
    pub wheelset: [S; SLOTS],
    pub track: [S; 2],
    pub rail_lateral: Option<[S; 2]>,
    /// The vertical force on each rail (z down) [N], table contact.
    pub rail_vertical: Option<[S; 2]>,
}

/// The wheel/rail contact model of every wheelset.
#[derive(Clone, Debug)]
pub(crate) enum Contact {
    Conical(conical::ConicalContact),
    Table(Box<table_contact::TableContact>),
}

/// Displacement (x, y, z) of the point `r` of a body with coordinates `q`
/// (slots y, z, φ, ψ, χ): `Δr_c + (A − I) r` for small angles (eq. 2.7,
/// with the pitch χ about y that the thesis leaves out). A wheelset has no
/// χ: its rotation about the axle (ϑ) does not move its axle boxes.
fn point_motion<S: Scalar>(q: &[S; SLOTS], r: &[f64; 3]) -> [S; 3] {
    let (y, z, phi, psi) = (q[0], q[1], q[2], q[3]);
    let chi = q[Dof::Pitch.slot()];
    [
        q[LONGITUDINAL] - psi * r[1] + chi * r[2],
        y + psi * r[0] - phi * r[2],
        z + phi * r[1] - chi * r[0],
    ]
}

/// Add the force `f` acting at point `r` to the generalised forces (the
/// moments are `r × f`).
fn add_point_force<S: Scalar>(force: &mut [S; SLOTS], r: &[S; 3], f: &[S; 3]) {
    force[LONGITUDINAL] += f[0];
    force[0] += f[1];
    force[1] += f[2];
    force[2] += r[1] * f[2] - r[2] * f[1];
    force[3] += r[0] * f[1] - r[1] * f[0];
    force[Dof::Pitch.slot()] += r[2] * f[0] - r[0] * f[2];
}

impl RailwayVehicle {
    /// The sensors' and the deflections' outputs, which come last.
    fn extra_outputs(&self) -> usize {
        SENSOR_OUTPUTS.len() * self.sensors.len()
            + DEFLECTION_OUTPUTS.len() * self.displacements.len()
    }

    /// Each listed element's deflection [m] (x, y, z), with the
    /// description's numbers `values` and the bodies' track `frames`.
    fn deflection_outputs(
        &self,
        x: &[f64],
        values: &[f64],
        frames: Option<&[curving::Frame]>,
        out: &mut [f64],
    ) {
        if self.displacements.is_empty() {
            return;
        }
        let mut motion = Motion::new();
        self.motion_of(x, &mut motion);
        let curve_frames = self.curve_frames(values, frames);
        for (&e, out) in self.displacements.iter().zip(out.chunks_mut(3)) {
            let element = &self.elements[e];
            let points = element.points_at(values);
            let deflection = self.deflection(element, &points, &motion, curve_frames);
            out.copy_from_slice(&deflection.relative);
        }
    }

    /// The curve with the bodies' frames and the speed, as the element
    /// deflections take them; None on straight track.
    fn curve_frames<'a>(
        &'a self,
        values: &[f64],
        frames: Option<&'a [curving::Frame]>,
    ) -> Option<(&'a curving::Curve, &'a [curving::Frame], f64)> {
        let speed = values[self.speed];
        self.curve
            .as_ref()
            .zip(frames)
            .map(|(curve, frames)| (curve, frames, speed))
    }

    /// Each sensor's lateral and vertical acceleration [m/s²]: the point's
    /// motion (eq. 2.7) applied to the body's accelerations, which the
    /// right-hand side gives as the rates of its velocity states, and in a
    /// curve laterally the frame's quasi-static V²/R cos β − g sin β.
    fn sensor_outputs(
        &self,
        t: f64,
        x: &[f64],
        values: &[f64],
        frames: Option<&[curving::Frame]>,
        out: &mut [f64],
    ) {
        if self.sensors.is_empty() {
            return;
        }
        let mut rates = vec![0.0; x.len()];
        self.rhs_with(t, x, values, &mut rates);
        for (sensor, out) in self.sensors.iter().zip(out.chunks_mut(2)) {
            let body = &self.bodies[sensor.body];
            let mut acceleration = [0.0; SLOTS];
            for (slot, state) in body.states.iter().enumerate() {
                if slot == Dof::Spin.slot() {
                    continue;
                }
                if let Some(i) = state {
                    acceleration[slot] = rates[i + 1];
                }
            }
            let point = point_motion(&acceleration, &sensor.at);
            // In a curve the track frame itself accelerates: a lateral
            // accelerometer also reads the cant deficiency's
            // V²/R cos β − g sin β, the curve load of eq. 2.14 per unit mass
            // with the opposite sign.
            let quasi_static = frames.map_or(0.0, |frames| {
                -curving::curve_loads(&frames[sensor.body], 1.0, 0.0, values[self.speed])[0]
            });
            out[0] = point[1] + quasi_static;
            out[1] = point[2];
        }
    }

    /// The rails under a wheelset at time `t` [s]: its track body's
    /// coordinates and velocities `rail` (moving track) plus the
    /// irregularities at x = start + V t.
    fn rail_position<S: Scalar>(
        &self,
        t: f64,
        speed: f64,
        rail: Option<&([S; SLOTS], [S; SLOTS])>,
        frame: Option<&curving::Frame>,
    ) -> RailPosition<S> {
        let zero = S::constant(0.0);
        let mut position = RailPosition {
            lateral: [zero; 2],
            vertical: [zero; 2],
            lateral_velocity: [zero; 2],
            vertical_velocity: [zero; 2],
            curvature: frame.map_or(0.0, |f| f.place.curvature),
        };
        if let Some((q, v)) = rail {
            let (y, z) = (Dof::Lateral.slot(), Dof::Vertical.slot());
            position.lateral = [q[y]; 2];
            position.vertical = [q[z]; 2];
            position.lateral_velocity = [v[y]; 2];
            position.vertical_velocity = [v[z]; 2];
        }
        if let Some((irregularities, start)) = &self.irregularities {
            let (deviation, slope) = irregularities.at(start + speed * t);
            for side in 0..2 {
                position.lateral[side] = position.lateral[side] + deviation.lateral[side];
                position.vertical[side] = position.vertical[side] + deviation.vertical[side];
                position.lateral_velocity[side] =
                    position.lateral_velocity[side] + speed * slope.lateral[side];
                position.vertical_velocity[side] =
                    position.vertical_velocity[side] + speed * slope.vertical[side];
            }
        }
        position
    }

    /// Coordinates and velocities (slots of [`Motion`]) of body `c`, the
    /// state read through `state`; a linked body's centre of gravity
    /// follows its host's link point.
    fn body_motion<S: Scalar>(
        &self,
        c: usize,
        state: &impl Fn(usize) -> S,
    ) -> ([S; SLOTS], [S; SLOTS]) {
        let body = &self.bodies[c];
        let zero = S::constant(0.0);
        let (mut position, mut velocity) = ([zero; SLOTS], [zero; SLOTS]);
        for (slot, index) in body.states.iter().enumerate() {
            if let Some(i) = *index {
                if slot == Dof::Spin.slot() {
                    velocity[slot] = state(i);
                } else {
                    position[slot] = state(i);
                    velocity[slot] = state(i + 1);
                }
            }
        }
        if let Some(link) = &body.link {
            let (host_position, host_velocity) = self.body_motion(link.host, state);
            for (own, host) in [
                (&mut position, &host_position),
                (&mut velocity, &host_velocity),
            ] {
                let [along, lateral, vertical] = point_motion(host, &link.point);
                own[LONGITUDINAL] = along;
                own[Dof::Lateral.slot()] = lateral;
                own[Dof::Vertical.slot()] = vertical;
            }
        }
        (position, velocity)
    }

    /// The wheel/rail forces on wheelset `b` and its track body at the
    /// state read through `state`; `None` when the contact cannot be
    /// evaluated (outside the geometry table).
    fn contact_forces<S: Scalar>(
        &self,
        t: f64,
        values: &[f64],
        b: usize,
        frames: Option<&[curving::Frame]>,
        state: &impl Fn(usize) -> S,
    ) -> Option<WheelsetForces<S>> {
        let (q, v, position) = self.wheelset_on_rails(t, values, b, frames, state)?;
        self.contact_on_rails(values, b, &q, &v, &position)
    }

    /// The wheel/rail forces on a wheelset with coordinates `q` and
    /// velocities `v` over rails at `position`.
    fn contact_on_rails<S: Scalar>(
        &self,
        values: &[f64],
        b: usize,
        q: &[S; SLOTS],
        v: &[S; SLOTS],
        position: &RailPosition<S>,
    ) -> Option<WheelsetForces<S>> {
        let speed = values[self.speed];
        let load = self.bodies[b].wheel_load;
        match &self.contact {
            Contact::Conical(c) => Some(c.forces(values, load, speed, q, v, position)),
            Contact::Table(c) => c.forces(values, load, speed, q, v, position),
        }
    }

    /// Wheelset `b`'s coordinates and velocities and where the rails under
    /// it are; `None` when it has left the beam track.
    #[allow(clippy::type_complexity)]
    fn wheelset_on_rails<S: Scalar>(
        &self,
        t: f64,
        values: &[f64],
        b: usize,
        frames: Option<&[curving::Frame]>,
        state: &impl Fn(usize) -> S,
    ) -> Option<([S; SLOTS], [S; SLOTS], RailPosition<S>)> {
        let speed = values[self.speed];
        let (q, v) = self.body_motion(b, state);
        let rail = self.rails[b].map(|r| self.body_motion(r, state));
        let mut position = self.rail_position(t, speed, rail.as_ref(), frames.map(|f| &f[b]));
        if let Some(beam) = &self.beam {
            // Eq. 7.4 at the wheelset, which moves along the rails: the
            // rail's velocity under it adds V times the rail's slope.
            let along = beam.position(speed, t, self.bodies[b].x)?;
            // Both directions share the length and modes: one set of shapes
            // (the assembly refuses a beam track with neither).
            let mut directions = beam.directions().peekable();
            let modes = directions
                .peek()
                .map(|(_, track, _)| track.modes_at(along))?;
            for (direction, track, first) in directions {
                for side in 0..2 {
                    let (u, slope, velocity) =
                        track.rail_motion(&modes, side, |i| state(first + i));
                    let (place, rate) = if direction == 0 {
                        (&mut position.lateral, &mut position.lateral_velocity)
                    } else {
                        (&mut position.vertical, &mut position.vertical_velocity)
                    };
                    place[side] += u;
                    rate[side] += velocity + slope * speed;
                }
            }
        }
        Some((q, v, position))
    }

    /// Why the right-hand side at `(t, x)` is not finite, by wheelset: off
    /// the beam track, outside the geometry table (with its range), contact
    /// forces that cannot be evaluated or are not finite.
    fn explain_with(&self, t: f64, x: &[f64], values: &[f64]) -> Option<String> {
        let frames = self.frames(values, t);
        let frames = frames.as_deref();
        let state = |i: usize| x[i];
        for (b, body) in self.bodies.iter().enumerate() {
            if !body.is_wheelset {
                continue;
            }
            let name = &body.name;
            let Some((q, v, position)) = self.wheelset_on_rails(t, values, b, frames, &state)
            else {
                return Some(format!(
                    "wheelset {name} has run off the end of the beam track at t = {t} s"
                ));
            };
            if let Contact::Table(c) = &self.contact {
                if let Some(why) = c.outside_table(&q, &position) {
                    return Some(format!("wheelset {name}: {why}"));
                }
            }
            match self.contact_on_rails(values, b, &q, &v, &position) {
                None => {
                    return Some(format!(
                        "the creep forces on wheelset {name} cannot be evaluated"
                    ))
                }
                Some(forces) if forces.wheelset.iter().any(|f| !f.is_finite()) => {
                    return Some(format!(
                        "the contact forces on wheelset {name} are not finite: {:?} (y, z, phi, psi, theta, x)",
                        forces.wheelset
                    ))
                }
                Some(_) => {}
            }
        }
        None
    }

    /// Add the wheel/rail forces on wheelset `b` (and on its track body)
    /// at state `x` to `force`; false when the contact cannot be evaluated.
    fn wheelset_contact(
        &self,
        t: f64,
        values: &[f64],
        b: usize,
        frames: Option<&[curving::Frame]>,
        x: &[f64],
        force: &mut [[f64; SLOTS]],
    ) -> bool {
        let Some(forces) = self.contact_forces(t, values, b, frames, &|i| x[i]) else {
            return false;
        };
        self.add_wheelset_forces(b, &forces, force);
        true
    }

    /// Add a wheelset's contact forces to the generalised forces of the
    /// wheelset `b` and of its track body.
    fn add_wheelset_forces(
        &self,
        b: usize,
        forces: &WheelsetForces<f64>,
        force: &mut [[f64; SLOTS]],
    ) {
        for (f, add) in force[b].iter_mut().zip(&forces.wheelset) {
            *f += add;
        }
        if let Some(r) = self.rails[b] {
            force[r][Dof::Lateral.slot()] += forces.track[0];
            force[r][Dof::Vertical.slot()] += forces.track[1];
        }
    }

    /// Every number of the description at parameters `p`.
    fn values_at(&self, p: &[f64]) -> Vec<f64> {
        let mut values = vec![0.0; self.quantity_count];
        self.quantities.evaluate(0.0, &[], p, &mut values);
        values
    }

    /// An element's deflection: its first end's point motion minus its
    /// second's, in the first body's track frame (eq. 2.18 in a curve, see
    /// [`RailwayVehicle::suspension_forces`]), its rate, and the second
    /// frame's turn relative to the first; `points` are its attachment
    /// points (see [`Element::points_at`]).
    fn deflection(
        &self,
        element: &Element,
        points: &[[f64; 3]; 2],
        motion: &Motion,
        frames: Option<(&curving::Curve, &[curving::Frame], f64)>,
    ) -> Deflection {
        let mut relative = [0.0; 3];
        let mut relative_velocity = [0.0; 3];
        // The second end's point motion, kept for the curve's turn.
        let mut second = ([0.0; 3], [0.0; 3]);
        for (side, sign) in [(0, 1.0), (1, -1.0)] {
            if let Some(b) = element.bodies[side] {
                let u = point_motion(&motion.position[b], &points[side]);
                let v = point_motion(&motion.velocity[b], &points[side]);
                for d in 0..3 {
                    relative[d] += sign * u[d];
                    relative_velocity[d] += sign * v[d];
                }
                second = (u, v);
            }
        }
        let turn = match (element.bodies, frames) {
            ([Some(a), Some(b)], Some((curve, frames, speed))) => {
                let frame = curve.relative(&frames[a], &frames[b], speed);
                let (u, v) = second;
                // The point from its frame's origin: a linked body
                // moves in its host's frame, from the link point.
                let origin = self.bodies[b].link.as_ref().map_or([0.0; 3], |l| l.point);
                let r = points[1];
                let point = [
                    origin[0] + r[0] + u[0],
                    origin[1] + r[1] + u[1],
                    origin[2] + r[2] + u[2],
                ];
                let moved = curving::cross(&frame.rotation, &point);
                let moving = curving::cross(&frame.rotation, &v);
                let swept = curving::cross(&frame.rotation_rate, &point);
                for d in 0..3 {
                    relative[d] -= moved[d] + frame.offset[d];
                    relative_velocity[d] -= moving[d] + swept[d] + frame.offset_rate[d];
                }
                Some(frame.rotation)
            }
            _ => None,
        };
        Deflection {
            relative,
            relative_velocity,
            turn,
        }
    }

    /// The suspension forces, eqs. 2.6 and 2.8 (appendix A, linearised);
    /// dampers with series stiffness (eqs. 2.10–2.11) also give the rate
    /// of their node state into `dx`.
    ///
    /// In a curve (`frames` per body) an element between bodies in
    /// different track frames measures the second body's point in the
    /// first body's frame, eq. 2.18: with B's frame rolled and turned by
    /// ω = (ζ, 0, α) and offset by o = (0, c, d) from A's, the deflection is
    /// u_A − u_B − ω × (r_B + u_B) − o, and B feels −f + ω × f.
    fn suspension_forces(
        &self,
        values: &[f64],
        x: &[f64],
        dx: &mut [f64],
        motion: &mut Motion,
        frames: Option<(&curving::Curve, &[curving::Frame], f64)>,
    ) {
        for element in &self.elements {
            let points = element.points_at(values);
            let Deflection {
                relative,
                relative_velocity,
                turn,
            } = self.deflection(element, &points, motion, frames);
            let mut f = [0.0; 3];
            for d in 0..3 {
                let k = element.stiffness[d].map_or(0.0, |q| values[q]);
                let c = element.damping[d].map_or(0.0, |q| values[q]);
                f[d] = -k * relative[d];
                match element.series[d] {
                    None => f[d] -= c * relative_velocity[d],
                    Some((series, state)) => {
                        // Spring k_s from body 1 to the node at w (measured
                        // like the relative displacement), damper c from the
                        // node to body 2: k_s (Δ − w) = c ẇ.
                        let k_s = values[series];
                        let w = x[state];
                        let through = k_s * (relative[d] - w);
                        dx[state] = through / c;
                        f[d] -= through;
                    }
                }
            }
            if let Some(b) = element.bodies[0] {
                add_point_force(&mut motion.force[b], &points[0], &f);
            }
            if let Some(b) = element.bodies[1] {
                let mut opposite = [-f[0], -f[1], -f[2]];
                if let Some(rotation) = turn {
                    let back = curving::cross(&rotation, &f);
                    for d in 0..3 {
                        opposite[d] += back[d];
                    }
                }
                add_point_force(&mut motion.force[b], &points[1], &opposite);
            }
        }
    }
}

impl System for RailwayVehicle {
    fn dimension(&self) -> usize {
        self.state_names.len()
    }

    fn state_names(&self) -> &[String] {
        &self.state_names
    }

    fn parameter_names(&self) -> &[String] {
        &self.parameter_names
    }

    fn default_parameters(&self) -> Vec<f64> {
        self.defaults.clone()
    }

    /// Evaluates the description's numbers at `p` on every call: bind the
    /// parameters ([`System::bind`]) for repeated evaluations.
    fn rhs(&self, t: f64, x: &[f64], p: &[f64], dx: &mut [f64]) {
        self.rhs_with(t, x, &self.values_at(p), dx);
    }

    /// The suspension, the curve loads and the links are affine in the
    /// state: their part of the Jacobian is a constant matrix, computed
    /// once per parameter vector from n + 1 evaluations without the
    /// contact. The wheel/rail forces are differentiated exactly, by
    /// forward mode ([`Dual`] numbers seeded along the states of the
    /// wheelset and its track body; KERF: 9 of 25), and passed through the
    /// linear map from forces to accelerations. Second contact patches, not
    /// written over [`Scalar`], are differenced instead
    /// (central, step `ε^(1/3) max(|x_j|, 1e-3)`); on a track layout (the
    /// frames depend on time) and on the beam track (the wheels move along
    /// the rails) the whole right-hand side is differenced.
    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], jac: MatMut<'_, f64>) {
        self.bind(p).jacobian(t, x, jac);
    }

    fn complete_start(&self, p: &[f64], x: &mut [f64], given: &[bool]) -> Vec<String> {
        self.seat_wheelsets(p, x, given)
    }

    fn explain_non_finite(&self, t: f64, x: &[f64], p: &[f64]) -> Option<String> {
        self.explain_with(t, x, &self.values_at(p))
    }

    /// The description's numbers at `p`, and (when first needed) the affine
    /// part of the Jacobian, computed once for all evaluations.
    fn bind(&self, p: &[f64]) -> Box<dyn BoundSystem + '_> {
        Box::new(BoundVehicle {
            vehicle: self,
            parameters: p.to_vec(),
            values: self.values_at(p),
            affine: std::sync::OnceLock::new(),
            affine_rows: std::sync::OnceLock::new(),
            contact: std::sync::Mutex::new(None),
        })
    }

    fn breakpoints(&self) -> &[crate::system::Breakpoints] {
        &self.breakpoints
    }
    fn is_autonomous(&self) -> bool {
        self.irregularities.is_none() && !self.on_layout() && self.beam.is_none()
    }

    /// On the beam track: each rail's lateral displacement under each
    /// wheelset [m] (`WS.rail_r_y`, `WS.rail_l_y`; thesis fig. 7.9). With a
    /// geometry-table contact, each wheel's force on its rail in track
    /// axes [N]: lateral `WS.Y_r`, `WS.Y_l` (positive to the right) and
    /// vertical `WS.Q_r`, `WS.Q_l` (positive down, the whole wheel load
    /// with the elastic normal contact), whose ratio Y/Q is the
    /// derailment quotient of Nadal's criterion.
    fn output_names(&self) -> Vec<String> {
        let wheelsets = || self.bodies.iter().filter(|b| b.is_wheelset);
        let mut names: Vec<String> = Vec::new();
        if let Some(beam) = &self.beam {
            let columns = beam.columns();
            let points = wheelsets()
                .map(|b| b.name.as_str())
                .chain(beam.probes.iter().map(|(name, _)| name.as_str()));
            names.extend(
                points.flat_map(|point| columns.iter().map(move |rail| format!("{point}.{rail}"))),
            );
        }
        if matches!(self.contact, Contact::Table(_)) {
            names.extend(wheelsets().flat_map(|b| {
                WHEEL_FORCES
                    .iter()
                    .map(move |force| format!("{}.{force}", b.name))
            }));
        }
        names.extend(self.sensors.iter().flat_map(|sensor| {
            SENSOR_OUTPUTS
                .iter()
                .map(move |column| format!("{}.{column}", sensor.name))
        }));
        names.extend(self.displacements.iter().flat_map(|&e| {
            DEFLECTION_OUTPUTS
                .iter()
                .map(move |column| format!("{}.{column}", self.elements[e].name))
        }));
        names
    }

    fn output_unit(&self, i: usize) -> Option<&'static str> {
        let names = self.output_names();
        let (_, column) = names.get(i)?.rsplit_once('.')?;
        Some(if WHEEL_FORCES.contains(&column) {
            "N"
        } else if SENSOR_OUTPUTS.contains(&column) && i >= names.len() - self.extra_outputs() {
            "m/s^2"
        } else {
            "m"
        })
    }

    fn outputs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        let values = self.values_at(p);
        let frames = self.frames(&values, t);
        let (out, extra) = out.split_at_mut(out.len() - self.extra_outputs());
        let (sensor_out, deflection_out) = extra.split_at_mut(2 * self.sensors.len());
        self.sensor_outputs(t, x, &values, frames.as_deref(), sensor_out);
        self.deflection_outputs(x, &values, frames.as_deref(), deflection_out);
        let mut written = 0;
        if let Some(beam) = &self.beam {
            let speed = values[self.speed];
            let mut rails = Vec::new();
            for body in self.bodies.iter().filter(|b| b.is_wheelset) {
                beam.displacements_at(x, beam.position(speed, t, body.x), &mut rails);
            }
            for (_, along) in &beam.probes {
                beam.displacements_at(x, Some(*along), &mut rails);
            }
            out[..rails.len()].copy_from_slice(&rails);
            written = rails.len();
        }
        if !matches!(self.contact, Contact::Table(_)) {
            return;
        }
        for (b, body) in self.bodies.iter().enumerate() {
            if !body.is_wheelset {
                continue;
            }
            let forces = self.contact_forces(t, &values, b, frames.as_deref(), &|i| x[i]);
            let (lateral, vertical) = match forces {
                Some(WheelsetForces {
                    rail_lateral: Some(y),
                    rail_vertical: Some(q),
                    ..
                }) => (y, q),
                _ => ([f64::NAN; 2], [f64::NAN; 2]),
            };
            out[written..written + 4].copy_from_slice(&[
                lateral[0],
                lateral[1],
                vertical[0],
                vertical[1],
            ]);
            written += 4;
        }
    }

    /// Exact (to rounding) when the contact is differentiated by forward
    /// mode and the track is not a layout; see [`System::jacobian`].
    fn has_exact_jacobian(&self) -> bool {
        !self.on_layout()
            && self.beam.is_none()
            && (0..self.bodies.len())
                .filter(|&b| self.bodies[b].is_wheelset)
                .all(|b| self.contact_is_exact(&self.contact_states(b)))
    }

    fn symmetry(&self) -> Option<&Symmetry> {
        self.symmetry.as_ref()
    }

    fn state_unit(&self, i: usize) -> Option<&'static str> {
        state_unit(&self.state_names[i])
    }

    /// The speed must be positive (the creepages divide by it, eq. 3.14),
    /// masses and the moments of inertia in use positive, and the
    /// suspension's stiffnesses and dampings not negative.
    fn check_parameters(&self, p: &[f64]) -> Result<(), String> {
        crate::system::check_finite_parameters(&self.parameter_names, p)?;
        let values = self.values_at(p);
        let speed = values[self.speed];
        if speed.is_nan() || speed <= 0.0 {
            return Err(format!(
                "the speed V = {speed} m/s is not positive (the creepages divide by it)"
            ));
        }
        for body in self.bodies.iter().filter(|b| !b.is_track) {
            let mass = values[body.mass];
            if mass.is_nan() || mass <= 0.0 {
                return Err(format!(
                    "body '{}' has mass {mass} kg, not positive",
                    body.name
                ));
            }
            for (axis, inertia) in ["x", "y", "z"].iter().zip(body.inertia) {
                if let Some(q) = inertia.filter(|&q| values[q].is_nan() || values[q] <= 0.0) {
                    return Err(format!(
                        "body '{}' has moment of inertia I{axis} = {} kg m², not positive",
                        body.name, values[q]
                    ));
                }
            }
        }
        for element in &self.elements {
            let coefficients = element
                .stiffness
                .iter()
                .map(|q| ("stiffness", *q))
                .chain(element.damping.iter().map(|q| ("damping", *q)))
                .chain(
                    element
                        .series
                        .iter()
                        .map(|s| ("series stiffness", s.map(|s| s.0))),
                );
            for (what, q) in coefficients {
                if let Some(q) = q.filter(|&q| values[q] < 0.0) {
                    return Err(format!(
                        "element '{}' has {what} {}, negative",
                        element.name, values[q]
                    ));
                }
            }
        }
        Ok(())
    }

    /// Displacements of a vehicle are millimetres, rotations milliradians:
    /// finite-difference steps scale with 1e-3 (the creep saturation has a
    /// kink at zero force, so a step that is a large part of the motion
    /// would bias the Jacobian).
    fn typical_size(&self, _i: usize) -> f64 {
        TYPICAL_STATE_SIZE
    }

    /// Lateral motions up to flange contact, about 10 mm: measured on the
    /// bundled vehicles (docs/cli.md), weight 1 (metres against m/s) steps
    /// across the conical bogie's two flange-contact folds of cycles,
    /// weight 1e4 finds them and keeps the other branches.
    fn arclength_scale(&self) -> f64 {
        1e-2
    }
}

impl RailwayVehicle {
    fn rhs_with(&self, t: f64, x: &[f64], values: &[f64], dx: &mut [f64]) {
        MOTION.with(|cell| {
            let mut motion = cell.borrow_mut();
            self.motion_of(x, &mut motion);
            let frames = self.frames(values, t);
            self.affine_forces(values, x, dx, &mut motion, frames.as_deref());
            let mut loads = [Vec::new(), Vec::new()];
            for b in 0..self.bodies.len() {
                if !self.bodies[b].is_wheelset {
                    continue;
                }
                let Some(forces) = self.contact_forces(t, values, b, frames.as_deref(), &|i| x[i])
                else {
                    // Outside the geometry table (or off the beam track): a
                    // non-finite rate stops the integration, which names the
                    // state and time.
                    dx.iter_mut().for_each(|v| *v = f64::NAN);
                    return;
                };
                self.add_wheelset_forces(b, &forces, &mut motion.force);
                // The contact above was evaluated, so the wheelset is on the rails.
                let beam_position = self
                    .beam
                    .as_ref()
                    .and_then(|beam| beam.position(values[self.speed], t, self.bodies[b].x));
                if let Some(along) = beam_position {
                    for (direction, on_rails) in [forces.rail_lateral, forces.rail_vertical]
                        .into_iter()
                        .enumerate()
                    {
                        for (side, force) in on_rails.into_iter().flatten().enumerate() {
                            loads[direction].push(RailLoad {
                                side,
                                x: along,
                                force,
                            });
                        }
                    }
                }
            }
            self.accelerations(values, Some(x), &mut motion.force, dx);
            if let Some(beam) = &self.beam {
                for (direction, track, first) in beam.directions() {
                    let range = first..first + track.track.dimension();
                    track.rates(&x[range.clone()], &loads[direction], &mut dx[range]);
                }
            }
        })
    }

    /// Every body's coordinates and velocities from the state `x`, forces
    /// zeroed; a linked body's centre of gravity follows its host's link
    /// point.
    fn motion_of(&self, x: &[f64], motion: &mut Motion) {
        motion.position.clear();
        motion.velocity.clear();
        for b in 0..self.bodies.len() {
            let (position, velocity) = self.body_motion(b, &|i| x[i]);
            motion.position.push(position);
            motion.velocity.push(velocity);
        }
        motion.force.clear();
        motion.force.resize(self.bodies.len(), [0.0; SLOTS]);
    }

    /// Each body's track frame at time `t` [s] (None on straight track); a
    /// linked body shares its host's.
    fn frames(&self, values: &[f64], t: f64) -> Option<Vec<curving::Frame>> {
        let speed = values[self.speed];
        self.curve.as_ref().map(|curve| {
            self.bodies
                .iter()
                .map(|body| {
                    let x = match &body.link {
                        Some(link) => self.bodies[link.host].x,
                        None => body.x,
                    };
                    curve.frame(values, t, speed, x)
                })
                .collect()
        })
    }

    /// The forces that are affine in the state: the suspension (and the
    /// rates of series-damper nodes into `dx`) and the curve loads.
    fn affine_forces(
        &self,
        values: &[f64],
        x: &[f64],
        dx: &mut [f64],
        motion: &mut Motion,
        frames: Option<&[curving::Frame]>,
    ) {
        let speed = values[self.speed];
        let curve_frames = self.curve_frames(values, frames);
        self.suspension_forces(values, x, dx, motion, curve_frames);
        if let Some(frames) = frames {
            for (b, body) in self.bodies.iter().enumerate() {
                if body.is_track {
                    continue;
                }
                let inertia_z = body.inertia[2].map_or(0.0, |q| values[q]);
                let [lateral, vertical, yaw] =
                    curving::curve_loads(&frames[b], values[body.mass], inertia_z, speed);
                let force = &mut motion.force[b];
                force[Dof::Lateral.slot()] += lateral;
                force[Dof::Vertical.slot()] += vertical;
                force[Dof::Yaw.slot()] += yaw;
            }
        }
    }

    /// The rates of the body states from the generalised forces `force`:
    /// links pass the forces on linked bodies to their hosts, then each
    /// body's accelerations. With the state `x`, the position rows get the
    /// velocities; without it (a derivative of the forces alone) they are
    /// left untouched.
    fn accelerations(
        &self,
        values: &[f64],
        x: Option<&[f64]>,
        force: &mut [[f64; SLOTS]],
        dx: &mut [f64],
    ) {
        for (b, body) in self.bodies.iter().enumerate() {
            if let Some(link) = &body.link {
                let f = force[b];
                let through = [
                    f[LONGITUDINAL],
                    f[Dof::Lateral.slot()],
                    f[Dof::Vertical.slot()],
                ];
                add_point_force(&mut force[link.host], &link.point, &through);
            }
        }
        for (b, body) in self.bodies.iter().enumerate() {
            let mass = values[body.mass];
            let inertia = |k: usize| body.inertia[k].map_or(f64::NAN, |q| values[q]);
            let divisor = [mass, mass, inertia(0), inertia(2), inertia(1), inertia(1)];
            let mut acceleration = [0.0; DOF_SLOTS];
            for slot in 0..DOF_SLOTS {
                acceleration[slot] = force[b][slot] / divisor[slot];
            }
            if self.hosts[b] {
                self.host_accelerations(b, values, &force[b], &mut acceleration);
            }
            for (slot, state) in body.states.iter().enumerate() {
                if let Some(i) = *state {
                    if slot == Dof::Spin.slot() {
                        dx[i] = acceleration[slot];
                    } else {
                        if let Some(x) = x {
                            dx[i] = x[i + 1];
                        }
                        dx[i + 1] = acceleration[slot];
                    }
                }
            }
        }
    }

    /// Accelerations of the free y, z, φ, ψ, χ of a host body `b`, whose
    /// generalised mass includes the bodies linked to it: each adds
    /// m Jᵀ J, J the small-angle motion of its link point (eq. 2.7), so
    /// eq. 2.12's m p̈ is carried by the host. `force` holds the host's
    /// generalised forces with the links' forces already added.
    fn host_accelerations(
        &self,
        b: usize,
        values: &[f64],
        force: &[f64; SLOTS],
        out: &mut [f64; DOF_SLOTS],
    ) {
        // The host's coordinates in the order of the mass matrix (the spin
        // perturbation is a wheelset's alone).
        const COORDINATES: [usize; 5] = [
            Dof::Lateral.slot(),
            Dof::Vertical.slot(),
            Dof::Roll.slot(),
            Dof::Yaw.slot(),
            Dof::Pitch.slot(),
        ];
        let body = &self.bodies[b];
        let inertia = |k: usize| body.inertia[k].map_or(0.0, |q| values[q]);
        let own = [
            values[body.mass],
            values[body.mass],
            inertia(0),
            inertia(2),
            inertia(1),
        ];
        let mut mass = [[0.0; 5]; 5];
        for s in 0..5 {
            mass[s][s] = own[s];
        }
        for linked in self
            .bodies
            .iter()
            .filter(|l| l.link.as_ref().is_some_and(|k| k.host == b))
        {
            let r = linked.link.as_ref().expect("linked").point;
            let m = values[linked.mass];
            // Rows x, y, z of J over (y, z, φ, ψ, χ).
            let jacobian = [
                [0.0, 0.0, 0.0, -r[1], r[2]],
                [1.0, 0.0, -r[2], r[0], 0.0],
                [0.0, 1.0, r[1], 0.0, -r[0]],
            ];
            for i in 0..5 {
                for j in 0..5 {
                    mass[i][j] += m * (0..3).map(|d| jacobian[d][i] * jacobian[d][j]).sum::<f64>();
                }
            }
        }
        // A locked slot's row and column become the identity with a zero
        // force, so its acceleration comes out 0 and the matrix stays
        // symmetric positive definite: Gaussian elimination needs no pivoting.
        let mut rhs = COORDINATES.map(|slot| force[slot]);
        for (s, &slot) in COORDINATES.iter().enumerate() {
            if body.states[slot].is_none() {
                for k in 0..5 {
                    mass[s][k] = 0.0;
                    mass[k][s] = 0.0;
                }
                mass[s][s] = 1.0;
                rhs[s] = 0.0;
            }
        }
        for k in 0..5 {
            for i in k + 1..5 {
                let factor = mass[i][k] / mass[k][k];
                for j in k..5 {
                    mass[i][j] -= factor * mass[k][j];
                }
                rhs[i] -= factor * rhs[k];
            }
        }
        let mut solution = [0.0; 5];
        for k in (0..5).rev() {
            let sum: f64 = (k + 1..5).map(|j| mass[k][j] * solution[j]).sum();
            solution[k] = (rhs[k] - sum) / mass[k][k];
        }
        for (s, &slot) in COORDINATES.iter().enumerate() {
            out[slot] = solution[s];
        }
    }
}

thread_local! {
    /// The right-hand side's work arrays, reused between calls.
    static MOTION: std::cell::RefCell<Motion> = const { std::cell::RefCell::new(Motion::new()) };
}

impl Motion {
    const fn new() -> Self {
        Self {
            position: Vec::new(),
            velocity: Vec::new(),
            force: Vec::new(),
        }
    }
}

impl RailwayVehicle {
    /// The rates without the wheel/rail forces, at time 0 (an autonomous
    /// vehicle's affine part does not depend on time).
    fn affine_rates(&self, values: &[f64], x: &[f64], motion: &mut Motion, dx: &mut [f64]) {
        dx.fill(0.0);
        self.motion_of(x, motion);
        let frames = self.frames(values, 0.0);
        self.affine_forces(values, x, dx, motion, frames.as_deref());
        self.accelerations(values, Some(x), &mut motion.force, dx);
    }

    /// The affine part of the Jacobian (suspension, links, curve loads) at
    /// the numbers `values`: n × n, row-major, from n + 1 evaluations without
    /// the contact.
    fn affine_jacobian(&self, values: &[f64]) -> Vec<f64> {
        let n = self.dimension();
        let mut motion = Motion::new();
        let mut matrix = vec![0.0; n * n];
        let mut state = vec![0.0; n];
        let (mut base, mut column) = (vec![0.0; n], vec![0.0; n]);
        self.affine_rates(values, &state, &mut motion, &mut base);
        for j in 0..n {
            // Exactly affine, so a unit step is exact to rounding.
            state[j] = 1.0;
            self.affine_rates(values, &state, &mut motion, &mut column);
            state[j] = 0.0;
            for i in 0..n {
                matrix[i * n + j] = column[i] - base[i];
            }
        }
        matrix
    }

    /// The contact's part of the Jacobian: the states the wheel/rail forces
    /// depend on, and for each the column of rates (`n` each, concatenated),
    /// from the forces' exact derivatives through the linear map from
    /// forces to accelerations; `None` where a force is not evaluable.
    fn contact_columns(&self, t: f64, x: &[f64], values: &[f64]) -> Option<(Vec<usize>, Vec<f64>)> {
        let n = self.dimension();
        let frames = self.frames(values, t);
        let mut contact_states = Vec::new();
        let mut contact_rates = Vec::new();
        for b in (0..self.bodies.len()).filter(|&b| self.bodies[b].is_wheelset) {
            let states = self.contact_states(b);
            let columns =
                self.contact_force_derivatives(t, x, values, b, frames.as_deref(), &states)?;
            // Forces to rates: the accelerations are linear in the forces.
            for (&j, mut force) in states.iter().zip(columns) {
                let start = contact_rates.len();
                contact_rates.resize(start + n, 0.0);
                self.accelerations(values, None, &mut force, &mut contact_rates[start..]);
                contact_states.push(j);
            }
        }
        Some((contact_states, contact_rates))
    }

    /// The Jacobian of a vehicle off track layouts: the affine part plus
    /// the contact forces' derivatives over the states they depend on. See
    /// [`System::jacobian`].
    fn structured_jacobian(
        &self,
        t: f64,
        x: &[f64],
        values: &[f64],
        affine: &[f64],
        mut jac: MatMut<'_, f64>,
    ) {
        let n = self.dimension();
        let Some((contact_states, contact_rates)) = self.contact_columns(t, x, values) else {
            jac.fill(f64::NAN);
            return;
        };
        let contact = || contact_states.iter().zip(contact_rates.chunks_exact(n));
        // Filled through slices of `jac`'s contiguous rows or columns:
        // element indexing costs a third of the whole Jacobian at n = 29.
        if let Some(mut rows) = jac.as_mut().try_as_row_major_mut() {
            for i in 0..n {
                let row = rows.as_mut().row_mut(i).as_slice_mut();
                row.copy_from_slice(&affine[i * n..(i + 1) * n]);
                for (&j, rates) in contact() {
                    row[j] += rates[i];
                }
            }
        } else if let Some(mut columns) = jac.as_mut().try_as_col_major_mut() {
            for j in 0..n {
                let column = columns.as_mut().col_mut(j).as_slice_mut();
                for (i, value) in column.iter_mut().enumerate() {
                    *value = affine[i * n + j];
                }
            }
            for (&j, rates) in contact() {
                let column = columns.as_mut().col_mut(j).as_slice_mut();
                for (value, rate) in column.iter_mut().zip(rates) {
                    *value += rate;
                }
            }
        } else {
            jac.copy_from(faer::MatRef::from_row_major_slice(affine, n, n));
            for (&j, rates) in contact() {
                for i in 0..n {
                    jac[(i, j)] += rates[i];
                }
            }
        }
    }

    /// True when the contact is written over [`Scalar`] throughout and
    /// the `states` it depends on fit a [`Dual`], so its derivatives are
    /// exact.
    fn contact_is_exact(&self, states: &[usize]) -> bool {
        let differentiable = match &self.contact {
            Contact::Conical(_) => true,
            Contact::Table(c) => c.differentiable(),
        };
        differentiable && states.len() <= DIRECTIONS
    }

    /// True on a track layout: the frames, and with them the affine part
    /// of the right-hand side, depend on time.
    fn on_layout(&self) -> bool {
        self.curve.as_ref().is_some_and(|c| c.is_layout())
    }

    /// The derivatives of the wheel/rail forces on wheelset `b` (and its
    /// track body) with respect to each of `states`, one force array per
    /// state: exact where the contact is written over [`Scalar`] ([`Dual`]
    /// numbers seeded along the states), otherwise central differences of
    /// the contact alone (step `ε^(1/3) max(|x_j|, 1e-3)`; second
    /// patches). `None` when the contact cannot be evaluated.
    fn contact_force_derivatives(
        &self,
        t: f64,
        x: &[f64],
        values: &[f64],
        b: usize,
        frames: Option<&[curving::Frame]>,
        states: &[usize],
    ) -> Option<Vec<Vec<[f64; SLOTS]>>> {
        let count = self.bodies.len();
        if self.contact_is_exact(states) {
            let state = |i: usize| match states.iter().position(|&j| j == i) {
                Some(k) => Dual::variable(x[i], k),
                None => Dual::constant(x[i]),
            };
            let forces = self.contact_forces(t, values, b, frames, &state)?;
            let columns = (0..states.len())
                .map(|k| {
                    let mut force = vec![[0.0; SLOTS]; count];
                    let along = WheelsetForces {
                        wheelset: forces.wheelset.map(|d| d.derivatives[k]),
                        track: forces.track.map(|d| d.derivatives[k]),
                        rail_lateral: None,
                        rail_vertical: None,
                    };
                    self.add_wheelset_forces(b, &along, &mut force);
                    force
                })
                .collect();
            return Some(columns);
        }
        let mut shifted = x.to_vec();
        let mut columns = Vec::with_capacity(states.len());
        for &j in states {
            let (at_plus, at_minus, width) = difference::points(x[j], TYPICAL_STATE_SIZE);
            let (mut plus, mut minus) = (vec![[0.0; SLOTS]; count], vec![[0.0; SLOTS]; count]);
            shifted[j] = at_plus;
            let ok_plus = self.wheelset_contact(t, values, b, frames, &shifted, &mut plus);
            shifted[j] = at_minus;
            let ok_minus = self.wheelset_contact(t, values, b, frames, &shifted, &mut minus);
            shifted[j] = x[j];
            if !(ok_plus && ok_minus) {
                return None;
            }
            for (p, m) in plus.iter_mut().zip(&minus) {
                for s in 0..SLOTS {
                    p[s] = (p[s] - m[s]) / width;
                }
            }
            columns.push(plus);
        }
        Some(columns)
    }

    /// The states the wheel/rail forces on wheelset `b` depend on: those
    /// of the wheelset, of its track body and of the hosts they are linked
    /// to.
    fn contact_states(&self, b: usize) -> Vec<usize> {
        let mut bodies = vec![b];
        bodies.extend(self.rails[b]);
        let mut k = 0;
        while k < bodies.len() {
            if let Some(link) = &self.bodies[bodies[k]].link {
                if !bodies.contains(&link.host) {
                    bodies.push(link.host);
                }
            }
            k += 1;
        }
        let mut states = Vec::new();
        for &c in &bodies {
            for (slot, state) in self.bodies[c].states.iter().enumerate() {
                if let Some(i) = *state {
                    states.push(i);
                    if slot != Dof::Spin.slot() {
                        states.push(i + 1);
                    }
                }
            }
        }
        states
    }
}

/// The SI unit of a vehicle state from its name: `BODY.y`, `.z` and node
/// states `NAME.w_DIR` in m, `BODY.phi`, `.psi`, `.chi` in rad, their `_dot` rates
/// per second, and the spin perturbation `BODY.theta` in rad/s.
pub fn state_unit(name: &str) -> Option<&'static str> {
    let (_, coordinate) = name.rsplit_once('.')?;
    Some(match coordinate {
        "y" | "z" => "m",
        "y_dot" | "z_dot" => "m/s",
        "phi" | "psi" | "chi" => "rad",
        "phi_dot" | "psi_dot" | "chi_dot" | "theta" => "rad/s",
        w if w.starts_with("w_") => "m",
        _ => return None,
    })
}

/// The wheel force outputs of each wheelset, in output order: lateral
/// right and left, vertical right and left [N].
const WHEEL_FORCES: [&str; 4] = ["Y_r", "Y_l", "Q_r", "Q_l"];

/// Typical size of vehicle states [m, rad, m/s, rad/s].
const TYPICAL_STATE_SIZE: f64 = 1e-3;

/// A vehicle at fixed parameters ([`System::bind`]): the description's
/// numbers evaluated once, the affine part of the Jacobian when it is
/// first needed.
struct BoundVehicle<'a> {
    vehicle: &'a RailwayVehicle,
    parameters: Vec<f64>,
    values: Vec<f64>,
    affine: std::sync::OnceLock<Vec<f64>>,
    /// The affine part's non-zeros by rows, for products with directions.
    affine_rows: std::sync::OnceLock<Vec<Vec<(usize, f64)>>>,
    /// The contact columns at the last `(t, x)` asked: the variational
    /// equations ask twice per stage (for Φ and for the parameter
    /// sensitivity), and the contact derivatives are the expensive part.
    contact: std::sync::Mutex<Option<ContactColumns>>,
}

/// The contact's Jacobian columns at one `(t, x)`.
struct ContactColumns {
    t: f64,
    x: Vec<f64>,
    states: Vec<usize>,
    rates: Vec<f64>,
}

impl BoundSystem for BoundVehicle<'_> {
    fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.vehicle.rhs_with(t, x, &self.values, dx);
    }

    fn explain_non_finite(&self, t: f64, x: &[f64]) -> Option<String> {
        self.vehicle.explain_with(t, x, &self.values)
    }

    fn jacobian(&self, t: f64, x: &[f64], jac: MatMut<'_, f64>) {
        let vehicle = self.vehicle;
        if vehicle.on_layout() || vehicle.beam.is_some() {
            central_difference_jacobian(vehicle, t, x, &self.parameters, jac);
            return;
        }
        let affine = self
            .affine
            .get_or_init(|| vehicle.affine_jacobian(&self.values));
        vehicle.structured_jacobian(t, x, &self.values, affine, jac);
    }

    fn jacobian_times(&self, t: f64, x: &[f64], directions: &[f64], k: usize, out: &mut [f64]) {
        let vehicle = self.vehicle;
        let n = x.len();
        if vehicle.on_layout() || vehicle.beam.is_some() {
            crate::system::jacobian_times_by_matrix(
                |jac| self.jacobian(t, x, jac),
                n,
                directions,
                k,
                out,
            );
            return;
        }
        let rows = self.affine_rows.get_or_init(|| {
            let affine = self
                .affine
                .get_or_init(|| vehicle.affine_jacobian(&self.values));
            (0..n)
                .map(|i| {
                    (0..n)
                        .filter(|&j| affine[i * n + j] != 0.0)
                        .map(|j| (j, affine[i * n + j]))
                        .collect()
                })
                .collect()
        });
        // `J V` without assembling `J`: the affine part's non-zeros times
        // `V`, plus each contact column times its state's row of `V`.
        let mut cache = self.contact.lock().unwrap_or_else(|e| e.into_inner());
        let cached = cache.as_ref().is_some_and(|c| c.t == t && c.x == x);
        if !cached {
            let Some((states, rates)) = vehicle.contact_columns(t, x, &self.values) else {
                *cache = None;
                out.fill(f64::NAN);
                return;
            };
            *cache = Some(ContactColumns {
                t,
                x: x.to_vec(),
                states,
                rates,
            });
        }
        let ContactColumns { states, rates, .. } = cache.as_ref().expect("just filled");
        out.fill(0.0);
        for (i, row) in rows.iter().enumerate() {
            let target = &mut out[i * k..(i + 1) * k];
            for &(j, a) in row {
                for (o, v) in target.iter_mut().zip(&directions[j * k..(j + 1) * k]) {
                    *o += a * v;
                }
            }
        }
        for (&j, column) in states.iter().zip(rates.chunks_exact(n)) {
            let source = &directions[j * k..(j + 1) * k];
            for (i, &rate) in column.iter().enumerate() {
                if rate != 0.0 {
                    for (o, v) in out[i * k..(i + 1) * k].iter_mut().zip(source) {
                        *o += rate * v;
                    }
                }
            }
        }
    }
}
