//! `bifur profile`: read, orient and smooth one profile and report its
//! curvature along the profile.

use super::common::finite_number;
use anyhow::{anyhow, Context, Result};
use bifur::io::partial::PartialFile;
use bifur::rail::profile::{Profile, ProfileKind, ProfileOptions};
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    Wheel,
    Rail,
}

#[derive(Args, Debug)]
pub struct ProfileArgs {
    /// Profile file: SIMPACK .prw/.prr, or two columns y z in mm.
    pub file: PathBuf,
    /// Wheel or rail.
    #[arg(long, value_enum)]
    pub kind: Kind,
    /// Mirror y (plain files).
    #[arg(long)]
    pub mirror: bool,
    /// The file's z points up (plain files).
    #[arg(long = "z-up")]
    pub z_up: bool,
    /// Spline smoothing value [m³] (0 interpolates).
    #[arg(value_parser = finite_number, long, default_value_t = 0.0)]
    pub smoothing: f64,
    /// Output spacing along the profile [mm].
    #[arg(value_parser = finite_number, long, default_value_t = 0.1)]
    pub step: f64,
    /// Output CSV: s, z, slope, curvature (SI, canonical orientation).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: ProfileArgs) -> Result<i32> {
    let text = bifur::io::input::read_text(&args.file, bifur::io::input::DESCRIPTION_LIMIT)
        .with_context(|| format!("{}: cannot read the file", args.file.display()))?;
    let kind = if args.kind == Kind::Wheel {
        ProfileKind::Wheel
    } else {
        ProfileKind::Rail
    };
    let options = ProfileOptions {
        mirror_y: args.mirror,
        z_up: args.z_up,
        smoothing: args.smoothing,
        ..Default::default()
    };
    let profile = Profile::from_text(&text, kind, &options)
        .map_err(|e| anyhow!("{}: {e}", args.file.display()))?;
    let (lo, hi) = profile.range();
    let step = args.step * 1e-3;
    if step.is_nan() || step <= 0.0 {
        anyhow::bail!("--step {} must be positive", args.step);
    }
    let count = ((hi - lo) / step).floor() as usize + 1;
    let samples: Vec<(f64, f64, f64, f64)> = (0..count)
        .map(|k| {
            let s = lo + k as f64 * step;
            let (z, slope, _) = profile.evaluate(s);
            (s, z, slope, profile.curvature(s))
        })
        .collect();
    let (k_min, k_max) = samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.3), b.max(p.3))
        });
    println!(
        "{} knots over s = {:.3} .. {:.3} mm (field side positive, z down)",
        profile.knots().count(),
        lo * 1e3,
        hi * 1e3
    );
    println!(
        "curvature from {k_min:.3} to {k_max:.3} 1/m (radius {:.1} mm at the sharpest)",
        1e3 / k_min.abs().max(k_max.abs())
    );
    if let Some(path) = &args.output {
        let mut file = PartialFile::create(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        writeln!(file, "s,z,slope,curvature")?;
        for (s, z, slope, k) in samples {
            writeln!(file, "{s:e},{z:e},{slope:e},{k:e}")?;
        }
        file.commit()
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(0)
}
