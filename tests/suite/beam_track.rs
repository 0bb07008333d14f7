//! Rails as beams on discrete sleepers (thesis §7.2): static deflections
//! against closed forms.

use bifur::rail::beam_track::{BallastSection, BeamTrack, PreparedBeamTrack, RailLoad};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// The static state under `loads`: the rates are affine in the state, so
/// the state with zero rates solves one linear system.
fn static_state(track: &PreparedBeamTrack, loads: &[RailLoad]) -> Vec<f64> {
    let n = track.track.dimension();
    let mut base = vec![0.0; n];
    track.rates(&vec![0.0; n], loads, &mut base);
    let mut matrix = Mat::<f64>::zeros(n, n);
    let mut unit = vec![0.0; n];
    let mut column = vec![0.0; n];
    for k in 0..n {
        unit[k] = 1.0;
        track.rates(&unit, loads, &mut column);
        unit[k] = 0.0;
        for r in 0..n {
            matrix[(r, k)] = column[r] - base[r];
        }
    }
    let rhs = Mat::from_fn(n, 1, |r, _| -base[r]);
    let solution = matrix.partial_piv_lu().solve(&rhs);
    (0..n).map(|r| solution[(r, 0)]).collect()
}

fn uic60_lateral(length: f64, modes: usize, spacing: f64) -> BeamTrack {
    BeamTrack {
        length,
        modes,
        bending_stiffness: 2.1e11 * 5.41e-6,
        mass_per_length: 60.0,
        sleeper_spacing: spacing,
        pad_stiffness: 0.0,
        pad_damping: 0.0,
        sleeper_mass: 150.0,
        ballast_stiffness: 4e7,
        ballast_damping: 0.0,
        ballast_sections: Vec::new(),
    }
}

#[test]
fn a_rail_without_pads_bends_like_a_simply_supported_beam() {
    // Truth: a pinned–pinned beam under F at x = a deflects by
    // w(x) = F b x (L² − b² − x²)/(6 EI L) for x ≤ a (b = L − a), and
    // symmetrically beyond. The modal terms fall as 1/n⁴, so the tail past
    // 60 modes is about 1/(3·60³) ≈ 2e-6 of the peak: bound 1e-5
    // (measured 3.5e-7).
    let track = uic60_lateral(10.0, 60, 1.0).prepare().unwrap();
    let (force, a) = (1e4, 3.7);
    let state = static_state(
        &track,
        &[RailLoad {
            side: 0,
            x: a,
            force,
        }],
    );
    let (ei, l) = (track.track.bending_stiffness, track.track.length);
    let exact = |x: f64| {
        let (x, a) = if x <= a { (x, a) } else { (l - x, l - a) };
        let b = l - a;
        force * b * x * (l * l - b * b - x * x) / (6.0 * ei * l)
    };
    let peak = exact(a);
    let mut worst: f64 = 0.0;
    for k in 1..20 {
        let x = k as f64 * 0.5;
        let (u, _, v) = track.rail_at(&state, 0, x);
        worst = worst.max((u - exact(x)).abs() / peak);
        assert_eq!(v, 0.0);
        // The other rail carries nothing.
        assert_eq!(track.rail_at(&state, 1, x).0, 0.0);
    }
    eprintln!("peak {peak:.4e} m, worst error {worst:.2e} of the peak");
    assert!(worst < 1e-5, "{worst}");
}

#[test]
fn rails_on_close_soft_sleepers_deflect_like_a_beam_on_an_elastic_foundation() {
    // Truth: an infinite beam on a continuous elastic foundation of modulus
    // k [N/m²] under a point load deflects by w0 = F β/(2k) under the load,
    // β = (k/(4 EI))^(1/4) (Hetényi). Both rails loaded alike at mid-track:
    // each sees per sleeper its pad in series with half the ballast, so
    // k = (1/k_pad + 2/k_ballast)⁻¹ / spacing. Sleepers every 0.1 m against
    // 1/β = 0.91 m, a track of 22/β, 200 modes: the discrete supports,
    // the ends and the truncation are each well under the 1 % allowed
    // (measured 4e-5).
    let mut numbers = uic60_lateral(20.0, 200, 0.1);
    numbers.pad_stiffness = 2e6;
    numbers.ballast_stiffness = 2e6;
    let track = numbers.prepare().unwrap();
    let force = 1e4;
    let loads = [0, 1].map(|side| RailLoad {
        side,
        x: 10.0,
        force,
    });
    let state = static_state(&track, &loads);
    let k = 1.0 / (1.0 / 2e6 + 2.0 / 2e6) / 0.1;
    let beta = (k / (4.0 * numbers.bending_stiffness)).powf(0.25);
    let expected = force * beta / (2.0 * k);
    let (right, _, _) = track.rail_at(&state, 0, 10.0);
    let (left, _, _) = track.rail_at(&state, 1, 10.0);
    eprintln!("w0 {right:.5e} m against Winkler {expected:.5e} m");
    assert!((right / expected - 1.0).abs() < 0.01);
    assert!((left - right).abs() < 1e-12 * right.abs());
}

#[test]
fn bad_beam_tracks_are_refused_naming_the_field() {
    let mut numbers = uic60_lateral(20.0, 200, 0.1);
    numbers.mass_per_length = 0.0;
    let (field, message) = numbers.prepare().unwrap_err();
    assert_eq!(field, "mass_per_length");
    assert!(message.contains("must be positive (got 0)"), "{message}");
    let mut numbers = uic60_lateral(20.0, 0, 0.1);
    numbers.modes = 0;
    assert_eq!(numbers.prepare().unwrap_err().0, "modes");
    let mut numbers = uic60_lateral(20.0, 10, 0.1);
    numbers.pad_damping = -1.0;
    assert_eq!(numbers.prepare().unwrap_err().0, "pad.damping");
}

/// A UIC60 rail pair vertically (E I_y) on pads and ballast, 60 m long,
/// sleepers every 0.625 m, 96 modes (the shortest half wavelength one
/// sleeper spacing); `sections` change the ballast along it.
fn uic60_vertical(ballast: f64, sections: Vec<BallastSection>) -> PreparedBeamTrack {
    BeamTrack {
        bending_stiffness: 2.1e11 * 3.055e-5,
        pad_stiffness: 2e8,
        ballast_stiffness: ballast,
        ballast_sections: sections,
        ..uic60_lateral(60.0, 96, 0.625)
    }
    .prepare()
    .unwrap()
}

/// Both rails' static deflection under 78 kN per rail at `x` [m].
fn deflection_under_load(track: &PreparedBeamTrack, x: f64) -> f64 {
    let loads = [0, 1].map(|side| RailLoad {
        side,
        x,
        force: 7.8e4,
    });
    let state = static_state(track, &loads);
    track.rail_at(&state, 0, x).0
}

#[test]
fn a_stretch_of_soft_ballast_carries_a_load_as_a_track_soft_throughout() {
    // Truth: the deflection under a load decays along the rail as
    // exp(−β x) with β ≈ 0.9 1/m on the soft ballast (β ≈ 1.4 on the
    // hard), so a load 10 m inside a 20 m stretch of soft ballast deflects
    // the rail as a track soft throughout, and a load 10 m into the hard
    // track as one hard throughout, to exp(−9) ≈ 1e-4: bound 1e-3. The
    // soft stretch's deflection is the larger by about (k_h/k_s)^(3/4)
    // with the pads in series (Winkler): between 3 and 6.
    let soft_stretch = vec![BallastSection {
        from: 20.0,
        to: 40.0,
        stiffness: 2e7,
        damping: 0.0,
    }];
    let sectioned = uic60_vertical(2e8, soft_stretch);
    let soft = uic60_vertical(2e7, Vec::new());
    let hard = uic60_vertical(2e8, Vec::new());
    assert_eq!(sectioned.track.ballast_at(31), (2e8, 0.0)); // at 19.69 m
    assert_eq!(sectioned.track.ballast_at(32), (2e7, 0.0)); // at 20.31 m
    assert_eq!(sectioned.track.ballast_at(63), (2e7, 0.0)); // at 39.69 m
    assert_eq!(sectioned.track.ballast_at(64), (2e8, 0.0)); // at 40.31 m
    let in_soft = deflection_under_load(&sectioned, 30.3);
    let uniform_soft = deflection_under_load(&soft, 30.3);
    let in_hard = deflection_under_load(&sectioned, 50.3);
    let uniform_hard = deflection_under_load(&hard, 50.3);
    eprintln!(
        "soft {in_soft:.5e} / {uniform_soft:.5e} m, hard {in_hard:.5e} / {uniform_hard:.5e} m"
    );
    assert!((in_soft / uniform_soft - 1.0).abs() < 1e-3);
    assert!((in_hard / uniform_hard - 1.0).abs() < 1e-3);
    let ratio = in_soft / in_hard;
    assert!((3.0..6.0).contains(&ratio), "{ratio}");
}

#[test]
fn overlapping_or_reversed_ballast_sections_are_refused() {
    let section = |from: f64, to: f64| BallastSection {
        from,
        to,
        stiffness: 2e7,
        damping: 0.0,
    };
    let track = |sections| BeamTrack {
        ballast_sections: sections,
        ..uic60_lateral(60.0, 20, 0.625)
    };
    let (field, message) = track(vec![section(10.0, 30.0), section(25.0, 40.0)])
        .prepare()
        .unwrap_err();
    assert_eq!(field, "ballast_sections");
    assert!(message.contains("overlap"), "{message}");
    let (_, message) = track(vec![section(30.0, 10.0)]).prepare().unwrap_err();
    assert!(message.contains("must lie before"), "{message}");
    assert!(track(vec![section(10.0, 30.0), section(30.0, 40.0)])
        .prepare()
        .is_ok());
}

/// The length [m] of the stretch around `x` where the rails are pushed down
/// by a single load there: between the first zero crossings of the
/// deflection on either side, in 1 cm steps.
fn dip_length(track: &PreparedBeamTrack, x: f64) -> f64 {
    let loads = [0, 1].map(|side| RailLoad {
        side,
        x,
        force: 7.8e4,
    });
    let state = static_state(track, &loads);
    let down = |at: f64| track.rail_at(&state, 0, at).0 > 0.0;
    let (mut lo, mut hi) = (x, x);
    while down(lo - 0.01) {
        lo -= 0.01;
    }
    while down(hi + 0.01) {
        hi += 0.01;
    }
    hi - lo
}

#[test]
fn a_wheel_dips_hard_and_soft_track_over_the_lengths_of_thesis_fig_8_24() {
    // Thesis §8.5, fig. 8.24: as the single-axle bogie passes, the track is
    // "disturbed" for 3.18 m on 200 MN/m ballast and 5.25 m on 20 MN/m.
    // Those are the lengths over which a beam on an elastic foundation
    // is pushed down under one load: between the zeros of
    // e^(−βx)(cos βx + sin βx), 3π/(2β). With our pads (200 MN/m per rail
    // and sleeper, bifur's choice) the static dips are 3.35 and 5.36 m
    // (the 30 m/s run of scripts/two_car_ballast.sh: 3.38 and 5.38 m),
    // within 10 % of the thesis's: the pad, which the thesis does not
    // print, moves them by that much.
    let sectioned = uic60_vertical(
        2e8,
        vec![BallastSection {
            from: 20.0,
            to: 40.0,
            stiffness: 2e7,
            damping: 0.0,
        }],
    );
    let soft = dip_length(&sectioned, 30.3);
    let hard = dip_length(&sectioned, 50.3);
    eprintln!("dips: hard {hard:.2} m, soft {soft:.2} m");
    assert!((hard / 3.18 - 1.0).abs() < 0.1, "{hard}");
    assert!((soft / 5.25 - 1.0).abs() < 0.1, "{soft}");
}
