//! The values a vehicle description may leave out, in one place, each with
//! where it comes from.

/// Track gauge [m], measured 14 mm below the rail crown: standard gauge
/// (EN 13848-1; thesis §3.1 uses it for every track it studies).
pub const GAUGE: f64 = 1.435;

/// Depth below the rail crown at which the gauge is measured [m]
/// (EN 13848-1's 14 mm).
pub const GAUGE_DEPTH: f64 = 0.014;

/// Largest lateral displacement of the wheelset in a contact geometry
/// table [m]: beyond the ±10 mm of thesis §3.1, so that flange contact
/// (S1002 on UIC60 at about 7 mm) lies well inside.
pub const TABLE_RANGE: f64 = 0.012;

/// Step of a contact geometry table [m]: 0.1 mm, twice the thesis's
/// 0.05 mm (§3.1); the interpolation between rows is what thesis §5.3
/// shows matters, and `"step"` refines it.
pub const TABLE_STEP: f64 = 1e-4;

/// The constant Hertzian spring c_hertz of elastic normal contact [N/m]
/// (thesis eq. 3.12, where it stands for the linearised Hertz law at the
/// static load; bifur's choice of value, `"stiffness"` sets it).
pub const HERTZ_SPRING: f64 = 1e9;

/// FASTSIM's strips across and elements along the contact ellipse
/// (bifur's choice; `"fastsim_grid"` sets it).
pub const FASTSIM_GRID: usize = 20;

/// FASTSIM grids accepted in a vehicle: fewer than 2 strips has no
/// interior; the cost grows with the square of the grid.
pub const FASTSIM_GRIDS: std::ops::RangeInclusive<usize> = 2..=100;

/// Width over which the corners of the conical contact's flange dead band
/// are rounded [m]: 0.1 mm, small against flange clearances of millimetres,
/// and a continuous stiffness for Newton's method (bifur's choice).
pub const FLANGE_SMOOTHING: f64 = 1e-4;

/// The distance between the rails' contact points that turns cant h into
/// the cant angle, sin β = h / base [m]: the thesis's β = h/1.5 (§2.5).
pub const CANT_BASE: f64 = 1.5;

/// Largest accepted gap for an independent second contact patch [m]
/// (thesis §3.2.2's two-point contact; bifur's bound).
pub const MAX_TWO_POINT_GAP: f64 = 5e-3;
