//! Rails as Euler–Bernoulli beams on discrete sleepers, in one direction
//! (thesis §7.2, eqs. 7.2–7.7, appendix D): each rail is a simply supported
//! beam of length `L` expanded in its mass-normalised modes
//! `p_n(x) = √(2/(m L)) sin(nπx/L)` (eqs. 7.4, 7.5), so that
//! `q̈_n + ω_n² q_n = Σ_k F_k p_n(x_k)` with `ω_n² = (EI/m)(nπ/L)⁴`
//! (eq. 7.6) for the point forces `F_k` on the rail: the pads, and the
//! wheels. The rails rest on rigid sleepers through pads (spring and damper,
//! eq. 7.3); the sleepers, each shared by both rails, rest on the ballast
//! (eq. 7.7), which may change along the track (§8.5).
//!
//! State layout: the right rail's `q_1 … q_N`, then its `q̇_1 … q̇_N`, the
//! same for the left rail, then per sleeper `u`, `u̇`: `4N + 2S` states.
//! Forces and displacements are positive in the same direction (lateral:
//! towards the right rail).

use crate::dual::Scalar;

/// The track's numbers (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct BeamTrack {
    /// Length of the modelled track `L` [m]; the rails are pinned at 0 and L.
    pub length: f64,
    /// Number of rail modes `N` per rail.
    pub modes: usize,
    /// Bending stiffness of one rail `EI` [N m²] (lateral: E I_z).
    pub bending_stiffness: f64,
    /// Mass of one rail per metre `m` [kg/m].
    pub mass_per_length: f64,
    /// Sleeper spacing [m]; sleeper i sits at `(i + ½) × spacing`.
    pub sleeper_spacing: f64,
    /// Pad between a rail and a sleeper: stiffness [N/m] and damping [N s/m].
    pub pad_stiffness: f64,
    /// Pad damping [N s/m].
    pub pad_damping: f64,
    /// Mass of one sleeper [kg].
    pub sleeper_mass: f64,
    /// Ballast under one sleeper: stiffness [N/m] and damping [N s/m].
    pub ballast_stiffness: f64,
    /// Ballast damping [N s/m].
    pub ballast_damping: f64,
    /// Stretches of track whose sleepers rest on other ballast (a bridge,
    /// a transition, a soft spot: thesis §8.5); the rest keeps
    /// `ballast_stiffness` and `ballast_damping`.
    pub ballast_sections: Vec<BallastSection>,
}

/// The ballast under the sleepers at `from ≤ x < to` along the track [m]:
/// stiffness [N/m] and damping [N s/m] per sleeper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallastSection {
    /// Start along the track [m].
    pub from: f64,
    /// End along the track [m] (the sleeper at `to` is outside).
    pub to: f64,
    /// Stiffness under one sleeper [N/m].
    pub stiffness: f64,
    /// Damping under one sleeper [N s/m].
    pub damping: f64,
}

/// A point force on one rail: `side` 0 right, 1 left; at `x` [m]; `force` [N].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RailLoad {
    /// 0 for the right rail, 1 for the left.
    pub side: usize,
    /// Position along the track [m].
    pub x: f64,
    /// Vertical force [N].
    pub force: f64,
}

impl BeamTrack {
    /// Check the numbers: `Err((field, message))`, the field named as in
    /// problem files (`pad.stiffness` for [`BeamTrack::pad_stiffness`]).
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let positive = [
            ("length", self.length),
            ("bending_stiffness", self.bending_stiffness),
            ("mass_per_length", self.mass_per_length),
            ("sleeper_spacing", self.sleeper_spacing),
            ("sleeper_mass", self.sleeper_mass),
        ];
        for (name, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err((name, format!("must be positive (got {value})")));
            }
        }
        let non_negative = [
            ("pad.stiffness", self.pad_stiffness),
            ("pad.damping", self.pad_damping),
            ("ballast.stiffness", self.ballast_stiffness),
            ("ballast.damping", self.ballast_damping),
        ];
        for (name, value) in non_negative {
            if !(value >= 0.0 && value.is_finite()) {
                return Err((name, format!("must be non-negative (got {value})")));
            }
        }
        let mut sections: Vec<&BallastSection> = self.ballast_sections.iter().collect();
        sections.sort_by(|a, b| a.from.total_cmp(&b.from));
        for (k, section) in self.ballast_sections.iter().enumerate() {
            if !(section.from.is_finite() && section.to.is_finite() && section.from < section.to) {
                return Err((
                    "ballast_sections",
                    format!(
                        "section {k}: from ({}) must lie before to ({}), both finite",
                        section.from, section.to
                    ),
                ));
            }
            for (name, value) in [
                ("stiffness", section.stiffness),
                ("damping", section.damping),
            ] {
                if !(value >= 0.0 && value.is_finite()) {
                    return Err((
                        "ballast_sections",
                        format!("section {k}: {name} must be non-negative (got {value})"),
                    ));
                }
            }
        }
        if let Some(pair) = sections.windows(2).find(|pair| pair[1].from < pair[0].to) {
            return Err((
                "ballast_sections",
                format!(
                    "the sections {}–{} m and {}–{} m overlap",
                    pair[0].from, pair[0].to, pair[1].from, pair[1].to
                ),
            ));
        }
        if self.modes == 0 || self.modes > 2000 {
            return Err((
                "modes",
                format!("must lie in 1..=2000 (got {})", self.modes),
            ));
        }
        if self.sleepers() == 0 || self.sleepers() > 20_000 {
            return Err((
                "sleeper_spacing",
                format!(
                    "length / sleeper_spacing gives {} sleepers: use 1 to 20000",
                    self.sleepers()
                ),
            ));
        }
        Ok(())
    }

    /// Number of sleepers `S`.
    pub fn sleepers(&self) -> usize {
        (self.length / self.sleeper_spacing).floor() as usize
    }

    /// Number of states, `4N + 2S`.
    pub fn dimension(&self) -> usize {
        4 * self.modes + 2 * self.sleepers()
    }

    /// Position of sleeper `i` [m].
    pub fn sleeper_position(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.sleeper_spacing
    }

    /// Mode `n` (from 1) and its slope at `x`: `(p_n(x), p_n'(x))`
    /// [1/√kg, 1/(m √kg)].
    pub fn mode(&self, n: usize, x: f64) -> (f64, f64) {
        let scale = (2.0 / (self.mass_per_length * self.length)).sqrt();
        let k = n as f64 * std::f64::consts::PI / self.length;
        let (sin, cos) = (k * x).sin_cos();
        (scale * sin, scale * k * cos)
    }

    /// The ballast under sleeper `i`: stiffness [N/m] and damping [N s/m]
    /// (its section's, else the track's own).
    pub fn ballast_at(&self, i: usize) -> (f64, f64) {
        let x = self.sleeper_position(i);
        self.ballast_sections
            .iter()
            .find(|s| s.from <= x && x < s.to)
            .map_or((self.ballast_stiffness, self.ballast_damping), |s| {
                (s.stiffness, s.damping)
            })
    }

    /// Circular frequency of mode `n` [rad/s].
    pub fn mode_frequency(&self, n: usize) -> f64 {
        let k = n as f64 * std::f64::consts::PI / self.length;
        k * k * (self.bending_stiffness / self.mass_per_length).sqrt()
    }

    /// Checked (see [`BeamTrack::validate`]), with the mode shapes at the
    /// sleepers tabulated.
    pub fn prepare(&self) -> Result<PreparedBeamTrack, (&'static str, String)> {
        self.validate()?;
        let shapes = (0..self.sleepers())
            .flat_map(|i| {
                let x = self.sleeper_position(i);
                (1..=self.modes).map(move |n| self.mode(n, x).0)
            })
            .collect();
        let frequencies = (1..=self.modes).map(|n| self.mode_frequency(n)).collect();
        let ballast = (0..self.sleepers()).map(|i| self.ballast_at(i)).collect();
        Ok(PreparedBeamTrack {
            track: self.clone(),
            shapes,
            frequencies,
            ballast,
        })
    }
}

/// A checked [`BeamTrack`] with its mode shapes at the sleepers.
#[derive(Clone, Debug)]
pub struct PreparedBeamTrack {
    /// The checked track.
    pub track: BeamTrack,
    /// `p_n(x_i)`, sleeper by sleeper.
    shapes: Vec<f64>,
    /// `ω_n` [rad/s].
    frequencies: Vec<f64>,
    /// Ballast stiffness [N/m] and damping [N s/m] under each sleeper.
    ballast: Vec<(f64, f64)>,
}

impl PreparedBeamTrack {
    /// The mode shapes and slopes `(p_n(x), p_n'(x))` at `x` [m], n = 1 … N.
    pub fn modes_at(&self, x: f64) -> Vec<(f64, f64)> {
        (1..=self.track.modes)
            .map(|n| self.track.mode(n, x))
            .collect()
    }

    /// Offset of rail `side`'s `q_1` in the track's states (its `q̇_1` is
    /// `N` further).
    pub fn rail_offset(&self, side: usize) -> usize {
        2 * self.track.modes * side
    }

    fn sleeper_offset(&self) -> usize {
        4 * self.track.modes
    }

    /// Displacement [m], slope [-] and velocity [m/s] of rail `side` at `x`.
    pub fn rail_at(&self, state: &[f64], side: usize, x: f64) -> (f64, f64, f64) {
        self.rail_motion(&self.modes_at(x), side, |i| state[i])
    }

    /// As [`PreparedBeamTrack::rail_at`] from the modes at the point
    /// ([`PreparedBeamTrack::modes_at`]), the track's state `i` read as
    /// `state(i)` (a [`Scalar`], so the vehicle can differentiate it).
    pub fn rail_motion<S: Scalar>(
        &self,
        modes: &[(f64, f64)],
        side: usize,
        state: impl Fn(usize) -> S,
    ) -> (S, S, S) {
        let (first, n) = (self.rail_offset(side), self.track.modes);
        let zero = S::constant(0.0);
        let (mut u, mut slope, mut velocity) = (zero, zero, zero);
        for (k, (p, dp)) in modes.iter().enumerate() {
            let q = state(first + k);
            u += q * *p;
            slope += q * *dp;
            velocity += state(first + n + k) * *p;
        }
        (u, slope, velocity)
    }

    /// The rates of the track's states under the point `loads` on the rails.
    pub fn rates(&self, state: &[f64], loads: &[RailLoad], rates: &mut [f64]) {
        let n_modes = self.track.modes;
        // Modal forces per rail, starting with the point loads.
        let mut modal = vec![vec![0.0; n_modes]; 2];
        for load in loads {
            for (n, f) in modal[load.side].iter_mut().enumerate() {
                *f += load.force * self.track.mode(n + 1, load.x).0;
            }
        }
        let sleepers = self.sleeper_offset();
        for i in 0..self.track.sleepers() {
            let (u_s, v_s) = (state[sleepers + 2 * i], state[sleepers + 2 * i + 1]);
            let mut on_sleeper = 0.0;
            let shapes = &self.shapes[i * n_modes..(i + 1) * n_modes];
            for (side, forces) in modal.iter_mut().enumerate() {
                let offset = self.rail_offset(side);
                let (mut u, mut v) = (0.0, 0.0);
                for (n, p) in shapes.iter().enumerate() {
                    u += p * state[offset + n];
                    v += p * state[offset + n_modes + n];
                }
                // Eq. 7.3: the pad pushes the sleeper with F, the rail with −F.
                let pad = self.track.pad_stiffness * (u - u_s) + self.track.pad_damping * (v - v_s);
                on_sleeper += pad;
                for (f, p) in forces.iter_mut().zip(shapes) {
                    *f -= pad * p;
                }
            }
            // Eq. 7.7, with this sleeper's ballast.
            let (ballast_stiffness, ballast_damping) = self.ballast[i];
            rates[sleepers + 2 * i] = v_s;
            rates[sleepers + 2 * i + 1] =
                (on_sleeper - ballast_damping * v_s - ballast_stiffness * u_s)
                    / self.track.sleeper_mass;
        }
        // Eq. 7.6.
        for (side, forces) in modal.iter().enumerate() {
            let offset = self.rail_offset(side);
            for n in 0..n_modes {
                let omega = self.frequencies[n];
                rates[offset + n] = state[offset + n_modes + n];
                rates[offset + n_modes + n] = forces[n] - omega * omega * state[offset + n];
            }
        }
    }
}
