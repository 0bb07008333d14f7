//! Contact-mechanics benchmarks. Run: `cargo bench --bench contact`.
//! These functions sit in the innermost loop of every vehicle simulation.

use bifur::rail::creep::{creep_forces, CreepContact, CreepLaw, Creepages, KALKER};
use bifur::rail::geometry::{geometry_table, GeometryParams, TrackSetup};
use bifur::rail::hertz::{hertz_contact, Material};
use bifur::rail::profile::{Profile, ProfileKind, ProfileOptions};
use bifur::rail::table::{ContactTable, Interpolation, Side};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// Nanoseconds per call of `work`, the median of 5 batches of `calls`.
fn nanoseconds(calls: usize, mut work: impl FnMut(usize)) -> f64 {
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            for k in 0..calls {
                work(k);
            }
            start.elapsed().as_secs_f64() / calls as f64 * 1e9
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[2]
}

fn main() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/profiles");
    let read = |name: &str| std::fs::read_to_string(data.join(name)).unwrap();
    let wheel = Profile::from_text(
        &read("MBench_S1002_v3.prw"),
        ProfileKind::Wheel,
        &ProfileOptions::default(),
    )
    .unwrap();
    let rail = Profile::from_text(
        &read("MBench_UIC60_v3.prr"),
        ProfileKind::Rail,
        &ProfileOptions::default(),
    )
    .unwrap();
    let setup = TrackSetup {
        inclination: 0.0,
        ..Default::default()
    };
    let params = GeometryParams::default();
    let start = Instant::now();
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    println!("| benchmark | figure |");
    println!("|---|---|");
    println!(
        "| geometry table S1002/UIC60, ±10 mm in 0.05 mm ({} rows) | {:.2} s |",
        table.rows.len(),
        seconds
    );
    for (label, method) in [
        ("linear", Interpolation::Linear),
        ("cubic spline", Interpolation::CubicSpline),
    ] {
        let lookup = ContactTable::new(&table, method).unwrap();
        let ns = nanoseconds(1_000_000, |k| {
            let y = -0.009 + 0.018 * ((k % 1000) as f64 / 1000.0);
            black_box(lookup.side(Side::Right, black_box(y)).unwrap());
        });
        println!("| table interpolation, {label}, one side | {ns:.1} ns |");
    }
    let material = Material::default();
    let ns = nanoseconds(100_000, |k| {
        black_box(hertz_contact(
            black_box(1.087 + 1e-6 * (k % 7) as f64),
            1.667,
            5e4,
            &material,
        ));
    });
    println!("| Hertz ellipse (elliptic integrals, e by bisection) | {ns:.0} ns |");
    let contact = CreepContact {
        a: 6e-3,
        b: 4e-3,
        normal_force: 7e4,
        friction: 0.3,
        coefficient_factors: KALKER,
    };
    let creepages = |k: usize| Creepages {
        longitudinal: 1e-3 * (k % 5) as f64,
        lateral: -2e-3,
        spin: 0.3,
    };
    for (law, name) in [
        (CreepLaw::ShenHedrickElkins, "Shen–Hedrick–Elkins"),
        (CreepLaw::Polach, "Polach"),
    ] {
        let ns = nanoseconds(1_000_000, |k| {
            black_box(creep_forces(law, &contact, &creepages(k), &material).unwrap());
        });
        println!("| {name} creep forces, one wheel | {ns:.1} ns |");
    }
    for grid in [10usize, 20] {
        let ns = nanoseconds(20_000, |k| {
            black_box(
                creep_forces(
                    CreepLaw::Fastsim {
                        strips: grid,
                        elements: grid,
                    },
                    &contact,
                    &creepages(k),
                    &material,
                )
                .unwrap(),
            );
        });
        println!("| FASTSIM {grid}×{grid}, one wheel | {ns:.0} ns |");
    }
    // The non-Hertzian patch (a reference tool, not for the inner loop).
    for elements in [16usize, 24, 32] {
        let start = Instant::now();
        let patch = bifur::rail::patch::contact_patch(
            &wheel, &rail, &setup, 3e-3, 6e4, &material, elements,
        )
        .unwrap();
        let candidates = patch.separation.iter().filter(|h| h.is_finite()).count();
        println!(
            "| non-Hertzian patch S1002/UIC60 at y = 3 mm, {elements} elements across ({candidates} can touch, half of them unknowns) | {:.2} s |",
            start.elapsed().as_secs_f64()
        );
    }
}
