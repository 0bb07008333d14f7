//! `bifur plot`: draw one or more result files (overlaid) to SVG or PNG.

use anyhow::{anyhow, bail, Result};
use bifur::plot::{layers_of_file, render, Axes, FigureStyle};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Result files (branch, curve, sweep, poincare, map, series, lyapunov);
    /// later files are drawn over earlier ones.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output figure: .svg or .png.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Quantity on the x axis where a format has a choice (a state for
    /// Poincaré sections and phase portraits of series).
    #[arg(long)]
    pub x: Option<String>,
    /// Quantity on the y axis: the state of a branch, sweep, series or
    /// section, or the observed state of a transient map.
    #[arg(long)]
    pub y: Option<String>,
    /// Figure title.
    #[arg(long)]
    pub title: Option<String>,
    /// Axis label overriding the first file's.
    #[arg(long = "x-label")]
    pub x_label: Option<String>,
    /// Axis label overriding the first file's.
    #[arg(long = "y-label")]
    pub y_label: Option<String>,
    /// Figure size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "900x600")]
    pub size: String,
}

pub fn run(args: PlotArgs) -> Result<i32> {
    let size = args
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .filter(|&(w, h)| (200..=8000).contains(&w) && (150..=8000).contains(&h))
        .ok_or_else(|| {
            anyhow!(
                "--size {}: expected WIDTHxHEIGHT, e.g. 900x600 (200..8000 pixels)",
                args.size
            )
        })?;
    if let Some(code) = sensitivity_chart(&args)? {
        return Ok(code);
    }
    let axes = Axes {
        x: args.x.clone(),
        y: args.y.clone(),
    };
    let mut files = Vec::new();
    for (k, path) in args.files.iter().enumerate() {
        files.push(layers_of_file(path, &axes, k).map_err(|e| anyhow!(e))?);
    }
    let style = FigureStyle {
        size,
        title: args.title.clone(),
        x_label: args.x_label.clone(),
        y_label: args.y_label.clone(),
    };
    if let Err(e) = render(&files, &args.output, &style) {
        bail!("{e}");
    }
    println!("wrote {}", args.output.display());
    Ok(0)
}

/// A `bifur.sensitivity/1` file plots as the bar chart of its ten largest
/// elasticities (alone: bars do not overlay); `None` for other files.
fn sensitivity_chart(args: &PlotArgs) -> Result<Option<i32>> {
    use bifur::io::sensitivity::{SensitivityFile, SENSITIVITY_FORMAT};
    let first = &args.files[0];
    let Ok(text) = bifur::io::input::read_text(first, bifur::io::input::DATA_LIMIT) else {
        return Ok(None);
    };
    let format = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v["format"].as_str().map(str::to_string));
    if format.as_deref() != Some(SENSITIVITY_FORMAT) {
        return Ok(None);
    }
    if args.files.len() > 1 {
        bail!(
            "{}: a sensitivity file plots alone, as a bar chart; give one file",
            first.display()
        );
    }
    let file: SensitivityFile = serde_json::from_str(&text)
        .map_err(|e| anyhow!("{}: not a {SENSITIVITY_FORMAT} file: {e}", first.display()))?;
    super::sensitivity::draw_chart(&file, 10, &args.output, args.title.as_deref())
        .map_err(|e| anyhow!("{e}"))?;
    println!("wrote {}", args.output.display());
    Ok(Some(0))
}
