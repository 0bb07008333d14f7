//! The vehicle's kinks for the integrators: per wheelset on table contact,
//! its table coordinate (its lateral displacement less the moving track's)
//! and the values at which the contact is not smooth
//! ([`TableContact::kinks`], both wheels).

use crate::rail::vehicle::table_contact::TableContact;
use crate::rail::vehicle::{Body, Dof};
use crate::system::Breakpoints;

/// One set of breakpoints per wheelset; none where the coordinate under the
/// wheels also moves with time (irregularities, beam rails), since the
/// kinks then do not lie at fixed values of the state.
pub(super) fn table_breakpoints(
    contact: &TableContact,
    bodies: &[Body],
    rails: &[Option<usize>],
    time_dependent_rails: bool,
) -> Vec<Breakpoints> {
    if time_dependent_rails {
        return Vec::new();
    }
    let right = contact.kinks();
    // The left wheel is looked up as the right one at minus its coordinate.
    let both: Vec<f64> = right.iter().flat_map(|&y| [y, -y]).collect();
    let lateral = Dof::Lateral.slot();
    let mut sets = Vec::new();
    for (b, body) in bodies.iter().enumerate() {
        if !body.is_wheelset {
            continue;
        }
        let Some(own) = body.states[lateral] else {
            continue;
        };
        let mut coordinate = vec![(own, 1.0)];
        if let Some(track) = rails[b] {
            if let Some(under) = bodies[track].states[lateral] {
                coordinate.push((under, -1.0));
            }
        }
        sets.push(Breakpoints::new(coordinate, both.clone()));
    }
    sets
}
