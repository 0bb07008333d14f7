//! Numerical chores written once for the whole crate: finite differences
//! ([`difference`]) and scalar roots ([`roots`]). Every site that needs one
//! calls it here, so there is one step rule and one implementation of each
//! root finder to test.

pub mod difference;
pub mod roots;
