//! The left/right mirror of a vehicle on straight track, as a signed
//! permutation of the states: lateral, roll and yaw coordinates flip,
//! mirrored pairs of bodies and elements swap.

use super::Assembly;
use crate::rail::vehicle::{Dof, DOF_SLOTS};
use crate::system::Symmetry;

impl Assembly<'_> {
    /// The mirror of the assembled vehicle (call only when it is
    /// symmetric).
    pub(super) fn symmetry(&self) -> Symmetry {
        let n = self.state_names.len();
        let mut sign = vec![1.0; n];
        for body in &self.bodies {
            for dof in [Dof::Lateral, Dof::Roll, Dof::Yaw] {
                if let Some(i) = body.states[dof.slot()] {
                    debug_assert!(dof.is_antisymmetric());
                    sign[i] = -1.0;
                    sign[i + 1] = -1.0;
                }
            }
        }
        let mut target: Vec<usize> = (0..n).collect();
        // Mirrored pairs of bodies swap (each slot with its partner's).
        for (b, partner) in self.partners.iter().enumerate() {
            if let Some(p) = *partner {
                for slot in 0..DOF_SLOTS {
                    let (mine, theirs) = (self.bodies[b].states[slot], self.bodies[p].states[slot]);
                    if let (Some(i), Some(j)) = (mine, theirs) {
                        target[i] = j;
                        if slot != Dof::Spin.slot() {
                            target[i + 1] = j + 1;
                        }
                    }
                }
            }
        }
        // Node states: a lateral node flips sign, longitudinal and vertical
        // ones keep it; mirrored pairs swap.
        for &(a, b) in &self.mirror_pairs {
            for d in 0..3 {
                let (first, second) = (self.elements[a].series[d], self.elements[b].series[d]);
                if let (Some((_, i)), Some((_, j))) = (first, second) {
                    target[i] = j;
                    target[j] = i;
                    let s = if d == 1 { -1.0 } else { 1.0 };
                    sign[i] = s;
                    sign[j] = s;
                }
            }
        }
        Symmetry { target, sign }
    }
}
