//! `bifur conicity`: equivalent conicity tanγe against amplitude (EN 15302).

use super::common::finite_number;
use anyhow::{anyhow, bail, Context, Result};
use bifur::io::partial::PartialFile;
use bifur::rail::conicity::{ConicityError, ConicityMethod, DeltaR};
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// EN 15302 integration of the linearised equation of motion.
    Integration,
    /// First-harmonic linearisation.
    Harmonic,
}

#[derive(Args, Debug)]
pub struct ConicityArgs {
    /// Rolling radius difference file: two columns y [mm], Δr [mm]; '#' comments.
    #[arg(long = "delta-r")]
    pub delta_r: Option<PathBuf>,
    /// Or compute Δr = r_r − r_l from wheel and rail profiles.
    #[command(flatten)]
    pub setup: super::geometry::SetupArgs,
    /// How tanγe is computed.
    #[arg(long, value_enum, default_value_t = Method::Integration)]
    pub method: Method,
    /// Smallest amplitude [mm].
    #[arg(value_parser = finite_number, long = "amplitude-min", default_value_t = 1.0)]
    pub amplitude_min: f64,
    /// Largest amplitude [mm].
    #[arg(value_parser = finite_number, long = "amplitude-max", default_value_t = 7.0)]
    pub amplitude_max: f64,
    /// Amplitude step [mm].
    #[arg(value_parser = finite_number, long = "amplitude-step", default_value_t = 0.1)]
    pub amplitude_step: f64,
    /// Output CSV with the columns amplitude_mm,tan_gamma_e.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: ConicityArgs) -> Result<i32> {
    let setup = &args.setup;
    let (delta_r, source) = match (
        &args.delta_r,
        setup.track.wheel.is_some() || setup.track.rail.is_some(),
    ) {
        (Some(_), true) => bail!("give either --delta-r FILE or --wheel/--rail, not both"),
        (Some(path), false) => {
            let text = bifur::io::input::read_text(path, bifur::io::input::DESCRIPTION_LIMIT)
                .with_context(|| format!("{}: cannot read the file", path.display()))?;
            let delta_r =
                DeltaR::from_text_mm(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
            (delta_r, path.display().to_string())
        }
        (None, true) => {
            let table = setup.table()?;
            let y = table.rows.iter().map(|r| r.y).collect();
            let d = table
                .rows
                .iter()
                .map(|r| r.right.rolling_radius - r.left.rolling_radius)
                .collect();
            let source = format!("{:?} on {:?}", setup.track.wheel, setup.track.rail);
            (
                DeltaR::new(y, d).map_err(|e| anyhow!("{source}: {e}"))?,
                source,
            )
        }
        (None, false) => bail!("give --delta-r FILE, or --wheel FILE --rail FILE"),
    };
    if args.amplitude_step.is_nan()
        || args.amplitude_step <= 0.0
        || args.amplitude_min <= 0.0
        || args.amplitude_max < args.amplitude_min
    {
        bail!("need 0 < --amplitude-min <= --amplitude-max and --amplitude-step > 0");
    }
    let method = match args.method {
        Method::Integration => ConicityMethod::Integration,
        Method::Harmonic => ConicityMethod::Harmonic,
    };
    let count = ((args.amplitude_max - args.amplitude_min) / args.amplitude_step + 1e-9).floor()
        as usize
        + 1;
    // Every amplitude that can be computed is; the others get no value
    // (an empty field in the file) and their reason on stderr.
    let mut rows: Vec<(f64, Option<f64>)> = Vec::new();
    for k in 0..count {
        let amplitude_mm = args.amplitude_min + k as f64 * args.amplitude_step;
        match delta_r.equivalent_conicity(amplitude_mm * 1e-3, method) {
            Ok(value) => rows.push((amplitude_mm, Some(value))),
            Err(error @ ConicityError::BadData(_)) => bail!("{source}: {error}"),
            Err(error) => {
                eprintln!("{source}: not computed: {error}");
                rows.push((amplitude_mm, None));
            }
        }
    }
    if rows.iter().all(|(_, v)| v.is_none()) {
        bail!("{source}: no amplitude could be computed (reasons above)");
    }
    println!("amplitude_mm  tan_gamma_e");
    for (a, v) in &rows {
        match v {
            Some(v) => println!("{a:12.2}  {v:.4}"),
            None => println!("{a:12.2}  -"),
        }
    }
    if let Some(path) = &args.output {
        let mut file = PartialFile::create(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        writeln!(file, "amplitude_mm,tan_gamma_e")?;
        for (a, v) in &rows {
            match v {
                Some(v) => writeln!(file, "{a:.4},{v:.6}")?,
                None => writeln!(file, "{a:.4},")?,
            }
        }
        file.commit()
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(0)
}
