//! `bifur creep`: creep forces of one contact, or a surface over
//! (ξx, ξy) as in thesis figs. 3.13/3.14.

use super::common::finite_number;
use super::ranges::parse_range;
use anyhow::{anyhow, bail, Context, Result};
use bifur::io::creep::{CreepSurface, SurfaceContact};
use bifur::rail::creep::{creep_forces, creep_surface, CreepContact, CreepLaw, Creepages, KALKER};
use bifur::rail::hertz::Material;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Law {
    /// Kalker's linear theory (eq. 3.17).
    Linear,
    /// Shen–Hedrick–Elkins (eqs. 3.19–3.21).
    She,
    /// Kalker's simplified theory FASTSIM.
    Fastsim,
    /// Polach's method (1999), spin included.
    Polach,
}

#[derive(Args, Debug)]
pub struct CreepArgs {
    /// Longitudinal semi-axis a [m].
    #[arg(value_parser = finite_number, long)]
    pub a: f64,
    /// Lateral semi-axis b [m].
    #[arg(value_parser = finite_number, long)]
    pub b: f64,
    /// Normal force N [N].
    #[arg(value_parser = finite_number, long = "N")]
    pub normal_force: f64,
    /// Coefficient of friction μ.
    #[arg(value_parser = finite_number, long, default_value_t = 0.3)]
    pub mu: f64,
    /// Longitudinal creepage ξx [-].
    #[arg(value_parser = finite_number, long = "xi-x", default_value_t = 0.0, allow_hyphen_values = true)]
    pub xi_x: f64,
    /// Lateral creepage ξy [-].
    #[arg(value_parser = finite_number, long = "xi-y", default_value_t = 0.0, allow_hyphen_values = true)]
    pub xi_y: f64,
    /// Spin creepage ξsp [1/m].
    #[arg(value_parser = finite_number, long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub spin: f64,
    /// Creep law.
    #[arg(long, value_enum, default_value_t = Law::She)]
    pub law: Law,
    /// FASTSIM grid: strips across and elements along the ellipse.
    #[arg(long, default_value_t = 20)]
    pub grid: usize,
    /// Factors on Kalker's coefficients C11, C22 and C23/C33 (positive):
    /// LONGITUDINAL,LATERAL,SPIN.
    #[arg(long, default_value = "1,1,1")]
    pub factors: String,
    /// Young's modulus [Pa].
    #[arg(value_parser = finite_number, long, default_value_t = 2.1e11)]
    pub young: f64,
    /// Poisson's ratio (Kalker's coefficients are tabulated for 0.25).
    #[arg(value_parser = finite_number, long, default_value_t = 0.25)]
    pub poisson: f64,
    /// Surface mode: range of ξx, MIN:MAX.
    #[arg(
        long = "xi-x-range",
        allow_hyphen_values = true,
        requires = "xi_y_range"
    )]
    pub xi_x_range: Option<String>,
    /// Surface mode: range of ξy, MIN:MAX.
    #[arg(
        long = "xi-y-range",
        allow_hyphen_values = true,
        requires = "xi_x_range"
    )]
    pub xi_y_range: Option<String>,
    /// Surface mode: points per axis.
    #[arg(long, default_value_t = 41)]
    pub steps: usize,
    /// Surface mode: output .json (bifur.creep-surface/1, plots with `bifur
    /// plot`) or .csv (xi_x, xi_y, Tx, Ty, Mz, Ty_over_muN).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// `--factors L,T,S`: three positive numbers.
fn coefficient_factors(text: &str) -> Result<[f64; 3]> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("--factors {text}: give three numbers, LONGITUDINAL,LATERAL,SPIN"))?;
    match values[..] {
        [l, t, s] if values.iter().all(|v| *v > 0.0 && v.is_finite()) => Ok([l, t, s]),
        _ => bail!("--factors {text}: give three positive numbers, LONGITUDINAL,LATERAL,SPIN"),
    }
}

pub fn run(args: CreepArgs) -> Result<i32> {
    let material = Material {
        young_modulus: args.young,
        poisson_ratio: args.poisson,
    };
    if (args.poisson - 0.25).abs() > 1e-12 {
        eprintln!("note: Kalker's coefficients are those for Poisson's ratio 0.25; --poisson only changes G");
    }
    let contact = CreepContact {
        a: args.a,
        b: args.b,
        normal_force: args.normal_force,
        friction: args.mu,
        coefficient_factors: coefficient_factors(&args.factors)?,
    };
    if args.law == Law::Fastsim {
        super::common::check_work(
            &format!("a FASTSIM grid of {0} x {0}", args.grid),
            (args.grid as f64).powi(2),
            1e6,
            "elements per evaluation",
            "use a smaller --grid (the default is 20)",
        )?;
    }
    let law = match args.law {
        Law::Linear => CreepLaw::Linear,
        Law::She => CreepLaw::ShenHedrickElkins,
        Law::Fastsim => CreepLaw::Fastsim {
            strips: args.grid,
            elements: args.grid,
        },
        Law::Polach => CreepLaw::Polach,
    };
    if let (Some(x_range), Some(y_range)) = (&args.xi_x_range, &args.xi_y_range) {
        let (x0, x1) = parse_range(x_range, "--xi-x-range")?;
        let (y0, y1) = parse_range(y_range, "--xi-y-range")?;
        if args.steps < 2 {
            bail!("--steps {} must be at least 2", args.steps);
        }
        let path = args
            .output
            .as_ref()
            .ok_or_else(|| anyhow!("surface mode writes a file: give -o FILE.json or FILE.csv"))?;
        let axis = |low: f64, high: f64| -> Vec<f64> {
            (0..args.steps)
                .map(|i| low + (high - low) * i as f64 / (args.steps - 1) as f64)
                .collect()
        };
        let (xs, ys) = (axis(x0, x1), axis(y0, y1));
        let points = creep_surface(law, &contact, &material, (&xs, &ys), args.spin)?;
        let surface = CreepSurface::new(
            super::command_line(),
            format!("{:?}", args.law).to_lowercase(),
            SurfaceContact {
                a: args.a,
                b: args.b,
                normal_force: args.normal_force,
                friction: args.mu,
                coefficient_factors: (contact.coefficient_factors != KALKER)
                    .then_some(contact.coefficient_factors),
            },
            args.spin,
            (xs, ys),
            points,
        );
        surface
            .write(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!(
            "wrote {} ({}×{} points, spin {} 1/m)",
            path.display(),
            args.steps,
            args.steps,
            args.spin
        );
        return Ok(0);
    }
    let creepages = Creepages {
        longitudinal: args.xi_x,
        lateral: args.xi_y,
        spin: args.spin,
    };
    let f = creep_forces(law, &contact, &creepages, &material).map_err(|e| anyhow!("{e}"))?;
    println!("Tx = {:.6e} N", f.longitudinal);
    println!("Ty = {:.6e} N", f.lateral);
    println!("Mz = {:.6e} N m", f.spin_moment);
    println!(
        "|T|/(mu N) = {:.6}",
        f.longitudinal.hypot(f.lateral) / (args.mu * args.normal_force)
    );
    println!("wear index W = {:.6e} N", f.wear_index(&creepages));
    Ok(0)
}
