//! The vehicle description inside a problem file (`"model": {"kind":
//! "railway", ...}`), as read from JSON. Every number may instead be an
//! expression of the problem's parameters (`"k": "1.0 * yaw_damping"`), so
//! speed, adhesion, stiffnesses and dampings are continuation parameters.
//! Documented in docs/formats.md.

use crate::field::{deserialize_tagged, from_nested};
use serde::{Deserialize, Deserializer};
use thiserror::Error;

/// A number, or an expression of parameters.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Quantity {
    /// A number.
    Number(f64),
    /// An expression of the problem's parameters.
    Expression(String),
}

/// `"model": {"kind": "railway", ...}`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailwaySpec {
    /// Forward speed V [m/s].
    pub speed: Quantity,
    /// The rigid bodies.
    pub bodies: Vec<BodySpec>,
    /// The springs, dampers and links between bodies.
    #[serde(default)]
    pub suspension: Vec<ElementSpec>,
    /// The wheel/rail contact.
    pub contact: ContactSpec,
    /// The track under the wheels.
    #[serde(default)]
    pub track: TrackSpec,
    /// Track irregularities felt at x = start + V t; absent: a perfect track.
    #[serde(default)]
    pub irregularities: Option<IrregularitySpec>,
    /// Curves and cant (thesis §2.5); absent: straight, level track.
    #[serde(default)]
    pub curve: Option<CurveSpec>,
    /// Accelerometers on the bodies (thesis §9.1: "the lateral
    /// accelerations on the single-axle bogie ... and on the car body
    /// above the two bogies were measured").
    #[serde(default)]
    pub sensors: Vec<SensorSpec>,
    /// Suspension elements whose deflection to write as outputs
    /// `NAME.dx`, `NAME.dy`, `NAME.dz` [m]: the first end's point motion
    /// minus the second's, as the element measures it (a yaw damper's
    /// stroke with its series spring, thesis figs. 9.12/9.13). Mirrored
    /// elements are named with their `_r`/`_l` suffix.
    #[serde(default)]
    pub displacements: Vec<String>,
}

/// `{"name": "car_front", "body": "car", "at": [x, y, z]}`: an
/// accelerometer at the point `at` [m] of `body` (from its centre of
/// gravity, x forward, y right, z down). Outputs `NAME.a_y` and `NAME.a_z`
/// [m/s²]: the point's lateral and vertical acceleration in the track
/// frame, from the body's accelerations and small rotations (eq. 2.7); in a
/// curve `a_y` also has the frame's quasi-static V²/R cos β − g sin β (the
/// cant deficiency's acceleration, what a lateral accelerometer reads;
/// `a_z` leaves out the curve's change of the effective gravity).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Unique name, the prefix of the outputs.
    pub name: String,
    /// The body the sensor is fixed to (a free body, not a linked one).
    pub body: String,
    /// Position on the body from its centre of gravity [m].
    pub at: [f64; 3],
}

/// `"curve"`: either a steady curve, `{"radius": R, "cant": h}` (numbers or
/// parameter expressions, so the radius can be continued), or a layout
/// run through at the speed V, `{"sections": [...], "start": s0}` (the
/// right-hand side then depends on time, like irregularities). Radius [m],
/// positive for a right-hand curve; cant [m], positive with the left rail
/// raised; `cant_base` [m]: the distance between the rails' contact points
/// that turns cant into the angle sin β = h / base (default 1.5, the thesis's
/// β = h/1.5).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    /// Curve radius [m], positive for a right-hand curve.
    #[serde(default)]
    pub radius: Option<Quantity>,
    /// Cant [m], positive with the left rail raised.
    #[serde(default)]
    pub cant: Option<Quantity>,
    /// A layout, section by section.
    #[serde(default)]
    pub sections: Option<Vec<SectionSpec>>,
    /// Where the vehicle's reference point (x = 0) is on the layout at t = 0 [m].
    #[serde(default)]
    pub start: Option<f64>,
    /// Distance between the contact points that turns cant into an angle [m].
    #[serde(default)]
    pub cant_base: Option<f64>,
}

/// One section of a layout: `{"length": 80}` (straight), `{"length": 200,
/// "radius": 300, "cant": 0.1}` (a circular curve) or `{"length": 50,
/// "transition": true}` (curvature and cant go linearly from the previous
/// section's to the next one's). Lengths, radius and cant [m].
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Length [m].
    pub length: f64,
    /// Radius [m] (absent: straight).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Cant [m] (absent: none).
    #[serde(default)]
    pub cant: Option<f64>,
    /// A transition between its neighbours.
    #[serde(default)]
    pub transition: bool,
}

/// `"irregularities": {"file": "irr.csv", "start": 0.0}`: a file of the
/// rails' deviations against position (see [`crate::rail::irregularity`]),
/// relative to the problem file, and the position [m] of the vehicle at
/// t = 0 (default 0).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrregularitySpec {
    /// The file, relative to the problem file.
    pub file: String,
    /// Position of the vehicle at t = 0 [m].
    #[serde(default)]
    pub start: Option<f64>,
}

/// What a body is; it decides the default degrees of freedom.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// A wheelset (rolls on the rails).
    Wheelset,
    /// A bogie frame.
    Frame,
    /// A car body.
    CarBody,
}

/// One rigid body (thesis table 2.1).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name, used by suspension elements.
    pub name: String,
    /// What the body is.
    pub kind: BodyKind,
    /// Mass [kg].
    pub mass: Quantity,
    /// Moments of inertia about the longitudinal (x), lateral (y) and
    /// vertical (z) axes [kg m²].
    pub inertia: InertiaSpec,
    /// Degrees of freedom among `y`, `z`, `phi`, `psi`, for wheelsets
    /// `theta` (the spin perturbation ϑ, eq. 2.1) and for other bodies
    /// `chi` (pitch, which the thesis adds for the car bodies of §8.5).
    /// Default: `y`, `psi`.
    #[serde(default)]
    pub dofs: Option<Vec<String>>,
    /// Link this body's centre of gravity to a point of another body
    /// (thesis §2.4.2.2): it then moves with that point in x, y and z, has
    /// only the rotations `phi`, `psi`, `chi` among its dofs (default none), and
    /// its forces and inertia act on the host through the link.
    #[serde(default)]
    pub link: Option<LinkSpec>,
    /// Longitudinal position of the centre of gravity in the vehicle,
    /// forward positive [m] (default 0). Only curves use it: bodies at
    /// different positions sit in differently turned track frames. A linked
    /// body takes its host's position plus its link point's.
    #[serde(default)]
    pub x: Option<f64>,
    /// For a body linked off the centre line (`link.at` with y ≠ 0): also
    /// make its mirror image at −y. The pair is named `NAME_r` (as written)
    /// and `NAME_l`; a mirrored element naming `NAME` joins `NAME_r` in its
    /// `_r` copy and `NAME_l` in its `_l` copy, and the left/right symmetry
    /// swaps the two bodies.
    #[serde(default)]
    pub mirror: bool,
    /// For a wheelset: the static load on each of its wheels [N], where the
    /// vehicle's axles carry different loads (a train of unlike cars);
    /// default the contact's `wheel_load` (table) or `saturation.wheel_load`
    /// (conical).
    #[serde(default)]
    pub wheel_load: Option<Quantity>,
}

/// `"link": {"to": "car", "at": [x, y, z]}`: the host body and the link
/// point on it, from the host's centre of gravity [m].
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// The host body.
    pub to: String,
    /// The link point on the host, from its centre of gravity [m].
    #[serde(default)]
    pub at: [f64; 3],
}

/// Moments of inertia [kg m²].
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// Roll inertia Ix [kg m²].
    #[serde(default)]
    pub x: Option<Quantity>,
    /// Pitch inertia Iy [kg m²].
    #[serde(default)]
    pub y: Option<Quantity>,
    /// Yaw inertia Iz [kg m²].
    #[serde(default)]
    pub z: Option<Quantity>,
}

/// Stiffness or damping per direction (missing directions are zero).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionalSpec {
    /// Longitudinal (x) value.
    #[serde(default)]
    pub x: Option<Quantity>,
    /// Lateral (y) value.
    #[serde(default)]
    pub y: Option<Quantity>,
    /// Vertical (z) value.
    #[serde(default)]
    pub z: Option<Quantity>,
}

/// A linear spring and damper between two bodies (eqs. 2.6–2.8): `between`
/// names two bodies, or one body and `"track"` (the reference moving at V).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    /// Unique name.
    pub name: String,
    /// The two bodies (or a body and `"track"`).
    pub between: [String; 2],
    /// Attachment point on the first body, from its centre of gravity
    /// [m] (x forward, y to the right, z down); each coordinate a number
    /// or an expression of parameters (a lever arm to vary).
    #[serde(default = "origin")]
    pub at: [Quantity; 3],
    /// Attachment point on the second body [m]; default the first body's
    /// point expressed from the second body's centre, i.e. `at`.
    #[serde(default)]
    pub at2: Option<[Quantity; 3]>,
    /// Stiffness per direction [N/m].
    #[serde(default)]
    pub stiffness: DirectionalSpec,
    /// Damping per direction [N s/m].
    #[serde(default)]
    pub damping: DirectionalSpec,
    /// Stiffness in series with the damper, per direction [N/m] (thesis
    /// §2.4.2.1, eqs. 2.10–2.11): where given, that direction's damper acts
    /// through this spring and the element gets a state `NAME.w_DIR`, the
    /// displacement of the node between them. The parallel `stiffness`
    /// still acts alongside.
    #[serde(default)]
    pub series_stiffness: DirectionalSpec,
    /// Also generate the mirror element (y → −y): names get `_r` (as
    /// written, the right side) and `_l`.
    #[serde(default)]
    pub mirror: bool,
}

/// The centre of gravity, an element's attachment point by default.
fn origin() -> [Quantity; 3] {
    [
        Quantity::Number(0.0),
        Quantity::Number(0.0),
        Quantity::Number(0.0),
    ]
}

/// Contact between every wheelset and the track, by `"kind"`.
#[derive(Clone, Debug)]
pub enum ContactSpec {
    /// `conical`: conical wheels on knife-edge rails with linear creep,
    /// optional saturation and a flange dead-band spring (the
    /// Cooperrider-type model).
    Conical(ConicalSpec),
    /// `table`: real wheel and rail profiles, a geometry table computed at
    /// load.
    Table(TableSpec),
}

impl<'de> Deserialize<'de> for ContactSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserialize_tagged(deserializer, &["conical", "table"], |kind, rest| {
            Ok(match kind {
                0 => ContactSpec::Conical(from_nested(rest)?),
                _ => ContactSpec::Table(from_nested(rest)?),
            })
        })
    }
}

/// A name in a vehicle description that is not one of the accepted ones,
/// with the message that says which are.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{0}")]
pub struct UnknownName(String);

/// The creep law of a table contact (`"law"`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(try_from = "String")]
pub enum CreepLawSpec {
    /// `she`: Shen–Hedrick–Elkins (the default).
    #[default]
    ShenHedrickElkins,
    /// `linear`: Kalker's linear theory.
    Linear,
    /// `fastsim`: Kalker's simplified theory on a grid of `fastsim_grid`.
    Fastsim,
}

/// Why a vehicle does not take Polach's creep law.
const POLACH_REFUSED: &str = "Polach's method is offered by `bifur creep` only: it is not \
    differentiable at zero creepage (its slope mixes C11 and C22 by direction), so a vehicle's \
    linearisation at rest, and with it the Hopf points, is not defined; use she";

impl TryFrom<String> for CreepLawSpec {
    type Error = UnknownName;
    fn try_from(name: String) -> Result<Self, UnknownName> {
        match name.as_str() {
            "she" => Ok(CreepLawSpec::ShenHedrickElkins),
            "linear" => Ok(CreepLawSpec::Linear),
            "fastsim" => Ok(CreepLawSpec::Fastsim),
            "polach" => Err(UnknownName(POLACH_REFUSED.into())),
            other => Err(UnknownName(format!(
                "'{other}' is not she, linear or fastsim"
            ))),
        }
    }
}

/// How the geometry table is interpolated between its rows
/// (`"interpolation"`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(try_from = "String")]
pub enum InterpolationSpec {
    /// `linear` (the default).
    #[default]
    Linear,
    /// `cubic`: a cubic spline (thesis §5.3 compares it with linear).
    Cubic,
    /// `monotone`: piecewise cubic Hermite, a continuous slope without the
    /// spline's overshoot next to contact jumps.
    Monotone,
}

impl TryFrom<String> for InterpolationSpec {
    type Error = UnknownName;
    fn try_from(name: String) -> Result<Self, UnknownName> {
        match name.as_str() {
            "linear" => Ok(InterpolationSpec::Linear),
            "cubic" => Ok(InterpolationSpec::Cubic),
            "monotone" => Ok(InterpolationSpec::Monotone),
            other => Err(UnknownName(format!(
                "'{other}' is not linear, cubic or monotone"
            ))),
        }
    }
}

/// The law of an elastic normal contact (`"normal": {"law": ...}`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(try_from = "String")]
pub enum NormalLawSpec {
    /// `constant`: a Hertzian spring, eq. 3.12 (the thesis's choice).
    Constant,
    /// `hertz`: N = (q/q(1))^{3/2}, eq. 3.10, with q(1) from the Hertz
    /// approach at 1 N at each contact position.
    Hertz,
}

impl TryFrom<String> for NormalLawSpec {
    type Error = UnknownName;
    fn try_from(name: String) -> Result<Self, UnknownName> {
        match name.as_str() {
            "constant" => Ok(NormalLawSpec::Constant),
            "hertz" => Ok(NormalLawSpec::Hertz),
            other => Err(UnknownName(format!("'{other}' is not constant or hertz"))),
        }
    }
}

/// `"contact": {"kind": "table", ...}`: profiles and set-up as for `bifur
/// geometry` (SI units here), the static wheel load and the creep law.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Wheel profile file (SIMPACK .prw or two columns), relative to the
    /// problem file.
    pub wheel: String,
    /// Rail profile file (.prr or two columns), relative to the problem file.
    pub rail: String,
    /// Rail inclination [rad]; default atan(1/40). 0 for a profile already canted.
    #[serde(default)]
    pub inclination: Option<f64>,
    /// Track gauge [m] at 14 mm below the crown; default 1.435.
    #[serde(default)]
    pub gauge: Option<f64>,
    /// Nominal rolling radius [m]; default 0.46.
    #[serde(default)]
    pub radius: Option<f64>,
    /// Largest lateral displacement in the table [m]; default 0.012.
    #[serde(default)]
    pub range: Option<f64>,
    /// Table step [m]; default 1e-4.
    #[serde(default)]
    pub step: Option<f64>,
    /// `linear` (default), `cubic` (thesis §5.3 compares the two) or
    /// `monotone` (piecewise cubic Hermite: a continuous slope without the
    /// spline's overshoot next to contact jumps; what continuation of small
    /// orbits needs).
    #[serde(default)]
    pub interpolation: InterpolationSpec,
    /// Smooth the wheel and rail profile curvatures of the table over this
    /// lateral width [m] (a cubic smoothing spline of that equivalent
    /// bandwidth), the other columns as computed: thesis §5.3, fig. 5.10,
    /// which smooths the curvature jumps that change the contact ellipse.
    /// Absent: none.
    #[serde(default)]
    pub curvature_smoothing: Option<f64>,
    /// Static load on each wheel [N].
    pub wheel_load: Quantity,
    /// Coefficient of adhesion μ [-].
    pub friction: Quantity,
    /// `she` (Shen–Hedrick–Elkins, default), `linear` (Kalker) or
    /// `fastsim` (Kalker's simplified theory, about 20 times slower).
    #[serde(default)]
    pub law: CreepLawSpec,
    /// FASTSIM's strips and elements per strip (default 20).
    #[serde(default)]
    pub fastsim_grid: Option<usize>,
    /// Factors on Kalker's creep coefficients (default 1 each).
    #[serde(default)]
    pub creep_factors: Option<CreepFactorsSpec>,
    /// Elastic normal contact (thesis §3.2.2, eqs. 3.10–3.13): the
    /// wheelsets' z and φ are then degrees of freedom and each normal force
    /// follows from the wheel's penetration into its rail. Absent: the
    /// normal forces are quasi-static and z, φ follow the rigid table.
    #[serde(default)]
    pub normal: Option<NormalSpec>,
    /// Two-point contact (thesis §3.2.2): a second contact point within
    /// this vertical gap [m] of touching becomes an independent contact
    /// patch with its own normal and creep forces. Needs `normal`; absent:
    /// one patch per wheel.
    #[serde(default)]
    pub two_point_gap: Option<f64>,
}

/// `"creep_factors": {"longitudinal": 0.9, "lateral": 1, "spin": 1}`:
/// factors on Kalker's C11, C22 and C23/C33 [-] (numbers or expressions;
/// positive; each absent one is 1).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreepFactorsSpec {
    /// Factor on C11 [-].
    #[serde(default)]
    pub longitudinal: Option<Quantity>,
    /// Factor on C22 [-].
    #[serde(default)]
    pub lateral: Option<Quantity>,
    /// Factor on C23 and C33 [-].
    #[serde(default)]
    pub spin: Option<Quantity>,
}

/// `"normal": {"law": "constant", "stiffness": 1e9}` or `{"law": "hertz"}`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// `constant` or `hertz`.
    pub law: NormalLawSpec,
    /// The constant Hertzian spring c_hertz [N/m]; default 1e9.
    #[serde(default)]
    pub stiffness: Option<Quantity>,
}

/// Conical wheels on knife-edge rails with Kalker's linear creep (`"kind": "conical"`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConicalSpec {
    /// Wheel conicity λ [-].
    pub conicity: Quantity,
    /// Nominal rolling radius r0 [m].
    pub rolling_radius: Quantity,
    /// Half the distance between the contact points a0 [m].
    pub half_gauge: Quantity,
    /// Kalker's longitudinal creep coefficient f11 = G c² C11 [N].
    pub f11: Quantity,
    /// Kalker's lateral creep coefficient f22 = G c² C22 [N].
    pub f22: Quantity,
    /// Saturation of the creep forces by the Johnson–Vermeulen cubic of
    /// eq. 3.20 at μN; absent: linear creep.
    #[serde(default)]
    pub saturation: Option<SaturationSpec>,
    /// Flange contact as a dead-band spring; absent: none.
    #[serde(default)]
    pub flange: Option<FlangeSpec>,
}

/// Saturation of the creep forces at μN.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaturationSpec {
    /// Coefficient of adhesion μ [-].
    pub friction: Quantity,
    /// Normal force on each wheel N [N].
    pub wheel_load: Quantity,
}

/// Flange contact as a dead-band spring.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlangeSpec {
    /// Lateral clearance before flange contact δ [m].
    pub clearance: Quantity,
    /// Lateral stiffness of the flange contact [N/m].
    pub stiffness: Quantity,
    /// Width over which the corners of the dead band are rounded [m];
    /// default 1e-4 (0 for a sharp dead band).
    #[serde(default)]
    pub smoothing: Option<Quantity>,
}

/// The track, by `"kind"`.
#[derive(Clone, Debug, Default)]
pub enum TrackSpec {
    /// `rigid`: rigid, straight, without irregularities.
    #[default]
    Rigid,
    /// The simple moving track of thesis §7.1 (eq. 7.1): under each
    /// wheelset a body of the given mass (both rails, sleepers and ballast
    /// moving as one, no roll) on lateral and vertical springs and dampers to
    /// the ground; it gets the states `WHEELSET_track.y` (and `.z` with an
    /// elastic normal contact, the only one with vertical dynamics).
    /// `moving`.
    Moving(MovingTrackSpec),
    /// Rails as Euler–Bernoulli beams on discrete sleepers, laterally,
    /// vertically or both (thesis §7.2, eqs. 7.2–7.7): each rail's modes over `length`, pads
    /// to sleepers shared by both rails, ballast under them; the wheels
    /// load the rails where they are, `start + V t + x_body` along the
    /// track, so the problem depends on time (simulation tools only).
    /// `beam`.
    Beam(BeamTrackSpec),
}

/// An object with no fields but its `kind`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoFields {}

impl<'de> Deserialize<'de> for TrackSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserialize_tagged(deserializer, &["rigid", "moving", "beam"], |kind, rest| {
            Ok(match kind {
                0 => {
                    from_nested::<NoFields>(rest)?;
                    TrackSpec::Rigid
                }
                1 => TrackSpec::Moving(from_nested(rest)?),
                _ => TrackSpec::Beam(from_nested(rest)?),
            })
        })
    }
}

/// Numbers of the beam track (SI units, plain numbers).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamTrackSpec {
    /// Modelled track length [m]; the rails are pinned at both ends.
    pub length: f64,
    /// Rail modes per rail.
    pub modes: usize,
    /// Lateral bending stiffness of one rail E I_z [N m²]. The lateral
    /// beams need it, `pad` and `ballast`; leave all three out for rails
    /// that are rigid laterally (a `vertical` track alone, thesis §8.5).
    #[serde(default)]
    pub bending_stiffness: Option<f64>,
    /// Rail mass per metre [kg/m].
    pub mass_per_length: f64,
    /// Sleeper spacing [m].
    pub sleeper_spacing: f64,
    /// Mass of one sleeper [kg].
    pub sleeper_mass: f64,
    /// Rail pad, per rail and sleeper: `{"stiffness": N/m, "damping": N s/m}`.
    #[serde(default)]
    pub pad: Option<SpringDamperSpec>,
    /// Ballast under one sleeper: `{"stiffness": N/m, "damping": N s/m}`.
    #[serde(default)]
    pub ballast: Option<SpringDamperSpec>,
    /// Stretches of other lateral ballast along the track.
    #[serde(default)]
    pub ballast_sections: Vec<BallastSectionSpec>,
    /// Where along the track the vehicle's x = 0 is at t = 0 [m].
    pub start: f64,
    /// The rails as beams vertically too (elastic normal contact only):
    /// the same length, modes, sleepers and start.
    #[serde(default)]
    pub vertical: Option<VerticalBeamSpec>,
    /// Points of the track whose rail displacements are outputs
    /// (`NAME.rail_r_z`, ... ; thesis fig. 8.24).
    #[serde(default)]
    pub probes: Vec<TrackProbeSpec>,
}

/// The vertical beam track's own numbers.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerticalBeamSpec {
    /// Vertical bending stiffness of one rail E I_y [N m²].
    pub bending_stiffness: f64,
    /// Rail pad, vertically, per rail and sleeper.
    pub pad: SpringDamperSpec,
    /// Ballast under one sleeper, vertically.
    pub ballast: SpringDamperSpec,
    /// Stretches of other vertical ballast along the track (thesis §8.5:
    /// 200 MN/m, 20 MN/m from 12.5 m to 37.5 m).
    #[serde(default)]
    pub ballast_sections: Vec<BallastSectionSpec>,
}

/// `{"from": m, "to": m, "stiffness": N/m, "damping": N s/m}`: the ballast
/// under the sleepers from `from` to `to` along the track; `damping`
/// defaults to the track's own ballast damping.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallastSectionSpec {
    /// Start along the track [m].
    pub from: f64,
    /// End along the track [m].
    pub to: f64,
    /// Stiffness under one sleeper [N/m].
    pub stiffness: f64,
    /// Damping under one sleeper [N s/m].
    #[serde(default)]
    pub damping: Option<f64>,
}

/// `{"name": "soft", "x": 25.0}`: a fixed point of the track [m along it]
/// whose rails' displacements are written as outputs.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackProbeSpec {
    /// Output prefix.
    pub name: String,
    /// Position along the track [m].
    pub x: f64,
}

/// A spring and a damper in parallel.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDamperSpec {
    /// Stiffness [N/m].
    pub stiffness: f64,
    /// Damping [N s/m].
    #[serde(default)]
    pub damping: f64,
}

/// A mass under each wheelset on springs and dampers to the ground (`"kind": "moving"`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingTrackSpec {
    /// Equivalent mass of the track section under a wheelset [kg].
    pub mass: Quantity,
    /// Stiffness to the ground, `y` and `z` [N/m].
    pub stiffness: DirectionalSpec,
    /// Damping to the ground, `y` and `z` [N s/m].
    #[serde(default)]
    pub damping: DirectionalSpec,
}
