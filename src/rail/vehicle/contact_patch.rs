//! One contact patch of a wheel: where it touches the rail (rolling radius,
//! contact angle, lateral distance, the gap to close) and its Hertz ellipse
//! at unit load (thesis §3.2.1) — what the table contact and the two-point
//! contact both look up.

use crate::dual::Scalar;
use crate::rail::hertz::{hertz_contact, Material};
use crate::rail::table::SideGeometry;

/// A Hertz contact at 1 N: semi-axes a, b and approach q(1) [m].
#[derive(Clone, Copy, Debug)]
pub(crate) struct UnitContact<T = f64> {
    pub a: T,
    pub b: T,
    pub approach: T,
}

/// Hertz semi-axes at 1 N for one side's geometry (half curvature sums:
/// longitudinal from the rolling circle in the contact plane, lateral from
/// the two profiles). `None` when the profiles conform (lateral sum ≤ 0).
pub(crate) fn unit_contact(side: &SideGeometry, material: &Material) -> Option<UnitContact> {
    let longitudinal = 0.5 * side.contact_angle.cos() / side.rolling_radius;
    let lateral = 0.5 * (side.wheel_curvature + side.rail_curvature);
    if lateral <= 0.0 {
        return None;
    }
    hertz_contact(longitudinal, lateral, 1.0, material).map(|h| UnitContact {
        a: h.a,
        b: h.b,
        approach: h.approach,
    })
}

/// One contact patch of the right wheel: the rigid contact point of a table
/// row, or interpolated between rows.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Patch<T = f64> {
    /// Rolling radius [m].
    pub rolling_radius: T,
    /// Contact angle [rad].
    pub contact_angle: T,
    /// Lateral distance of the contact from the wheelset centre [m].
    pub lateral_distance: T,
    /// Vertical gap [m] between wheel and rail at this point when the
    /// wheelset sits at its rigid contact position (0 for the main contact).
    pub gap: T,
    /// Hertz ellipse and approach at 1 N.
    pub unit: UnitContact<T>,
}

impl Patch {
    /// The patch as constants of another scalar type.
    pub fn lift<S: Scalar>(&self) -> Patch<S> {
        Patch {
            rolling_radius: S::constant(self.rolling_radius),
            contact_angle: S::constant(self.contact_angle),
            lateral_distance: S::constant(self.lateral_distance),
            gap: S::constant(self.gap),
            unit: UnitContact {
                a: S::constant(self.unit.a),
                b: S::constant(self.unit.b),
                approach: S::constant(self.unit.approach),
            },
        }
    }
}

/// The main contact of a side as a patch.
pub(crate) fn main_patch<S: Scalar>(geometry: &SideGeometry<S>, unit: UnitContact<S>) -> Patch<S> {
    Patch {
        rolling_radius: geometry.rolling_radius,
        contact_angle: geometry.contact_angle,
        lateral_distance: geometry.lateral_distance,
        gap: S::constant(0.0),
        unit,
    }
}
