//! `bifur geometry`: the wheel/rail contact geometry table from profiles.

use super::common::finite_number;
use anyhow::{anyhow, bail, Context, Result};
use bifur::io::geometry::write_geometry;
use bifur::rail::geometry::{
    geometry_table, GeometryParams, GeometryTable, RailPlacement, TrackSetup,
};
use bifur::rail::profile::{Profile, ProfileKind, ProfileOptions};
use clap::Args;
use std::path::{Path, PathBuf};

/// Profiles and track set-up (lengths in mm as engineers write them).
#[derive(Args, Debug, Clone)]
pub struct TrackArgs {
    /// Wheel profile: SIMPACK .prw, or two columns y z in mm.
    #[arg(long)]
    pub wheel: Option<PathBuf>,
    /// Rail profile: SIMPACK .prr, or two columns y z in mm.
    #[arg(long)]
    pub rail: Option<PathBuf>,
    /// Rail inclination, as 1/40, 1/20 or a number (0 for a rail profile
    /// already canted, like the Manchester UIC60 file).
    #[arg(long, default_value = "1/40")]
    pub inclination: String,
    /// Track gauge [mm].
    #[arg(value_parser = finite_number, long, default_value_t = 1435.0)]
    pub gauge: f64,
    /// Depth below the rail top at which the gauge is measured [mm].
    #[arg(value_parser = finite_number, long = "gauge-depth", default_value_t = 14.0)]
    pub gauge_depth: f64,
    /// Flange-back spacing [mm].
    #[arg(value_parser = finite_number, long = "flange-back", default_value_t = 1360.0)]
    pub flange_back: f64,
    /// Wheel profile datum from the flange back [mm].
    #[arg(value_parser = finite_number, long, default_value_t = 70.0)]
    pub datum: f64,
    /// Nominal rolling radius [mm].
    #[arg(value_parser = finite_number, long, default_value_t = 460.0)]
    pub radius: f64,
    /// Spline smoothing value [m³] for both profiles (0 interpolates).
    #[arg(value_parser = finite_number, long, default_value_t = 0.0)]
    pub smoothing: f64,
    /// Mirror the wheel file's y (flange at positive y in a plain file).
    #[arg(long = "wheel-mirror")]
    pub wheel_mirror: bool,
    /// The wheel file's z points up (plain files).
    #[arg(long = "wheel-z-up")]
    pub wheel_z_up: bool,
    /// Mirror the rail file's y (gauge face at positive y in a plain file).
    #[arg(long = "rail-mirror")]
    pub rail_mirror: bool,
    /// The rail file's z points up (plain files).
    #[arg(long = "rail-z-up")]
    pub rail_z_up: bool,
}

/// Profiles, track set-up and the table's lateral displacements.
#[derive(Args, Debug, Clone)]
pub struct SetupArgs {
    #[command(flatten)]
    pub track: TrackArgs,
    /// Largest lateral displacement [mm].
    #[arg(value_parser = finite_number, long, default_value_t = 10.0)]
    pub range: f64,
    /// Step of the lateral displacement [mm].
    #[arg(value_parser = finite_number, long, default_value_t = 0.05)]
    pub step: f64,
    /// Second contacts within this gap are flagged as two-point contact [mm].
    #[arg(value_parser = finite_number, long = "two-point-gap", default_value_t = 0.1)]
    pub two_point_gap: f64,
}

/// `1/40` or a plain number into an angle [rad].
fn inclination(text: &str) -> Result<f64> {
    let ratio = match text.split_once('/') {
        Some((a, b)) => {
            let (a, b): (f64, f64) = (a.trim().parse()?, b.trim().parse()?);
            if b == 0.0 {
                bail!("--inclination {text}: division by zero");
            }
            a / b
        }
        None => text
            .trim()
            .parse()
            .with_context(|| format!("--inclination {text}: not a number or a ratio like 1/40"))?,
    };
    Ok(ratio.atan())
}

fn load(
    path: &Path,
    kind: ProfileKind,
    mirror: bool,
    z_up: bool,
    smoothing: f64,
) -> Result<Profile> {
    let text = bifur::io::input::read_text(path, bifur::io::input::DESCRIPTION_LIMIT)
        .with_context(|| format!("{}: cannot read the file", path.display()))?;
    let options = ProfileOptions {
        mirror_y: mirror,
        z_up,
        smoothing,
        ..Default::default()
    };
    Profile::from_text(&text, kind, &options).map_err(|e| anyhow!("{}: {e}", path.display()))
}

impl TrackArgs {
    /// Read the profiles and build the track set-up (SI units).
    pub fn load(&self) -> Result<(Profile, Profile, TrackSetup)> {
        for (value, name) in [
            (self.gauge, "--gauge"),
            (self.flange_back, "--flange-back"),
            (self.radius, "--radius"),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                bail!("{name} {value} must be positive (millimetres)");
            }
        }
        let (Some(wheel_path), Some(rail_path)) = (&self.wheel, &self.rail) else {
            bail!("give both profiles: --wheel FILE --rail FILE");
        };
        let wheel = load(
            wheel_path,
            ProfileKind::Wheel,
            self.wheel_mirror,
            self.wheel_z_up,
            self.smoothing,
        )?;
        let rail = load(
            rail_path,
            ProfileKind::Rail,
            self.rail_mirror,
            self.rail_z_up,
            self.smoothing,
        )?;
        let setup = TrackSetup {
            rails: RailPlacement::Gauge {
                gauge: self.gauge * 1e-3,
                depth: self.gauge_depth * 1e-3,
            },
            inclination: inclination(&self.inclination)?,
            flange_back_spacing: self.flange_back * 1e-3,
            datum_offset: self.datum * 1e-3,
            nominal_radius: self.radius * 1e-3,
        };
        Ok((wheel, rail, setup))
    }
}

impl SetupArgs {
    /// Read the profiles and compute the table.
    pub fn table(&self) -> Result<GeometryTable> {
        for (value, name) in [(self.range, "--range"), (self.step, "--step")] {
            if !(value > 0.0 && value.is_finite()) {
                bail!("{name} {value} must be positive (millimetres)");
            }
        }
        let (wheel, rail, setup) = self.track.load()?;
        let params = GeometryParams {
            range: self.range * 1e-3,
            step: self.step * 1e-3,
            two_point_gap: self.two_point_gap * 1e-3,
            ..Default::default()
        };
        geometry_table(&wheel, &rail, &setup, &params).map_err(|e| anyhow!("{e}"))
    }
}

#[derive(Args, Debug)]
pub struct GeometryArgs {
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Output: .json (bifur.geometry/1) or .csv.
    #[arg(short, long, default_value = "geometry.json")]
    pub output: PathBuf,
}

pub fn run(args: GeometryArgs) -> Result<i32> {
    let started = std::time::Instant::now();
    let table = args.setup.table()?;
    let seconds = started.elapsed().as_secs_f64();
    write_geometry(&args.output, &table, &super::command_line())
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    println!(
        "{} rows written to {} in {seconds:.2} s",
        table.rows.len(),
        args.output.display()
    );
    for (a, b, side) in &table.jumps {
        println!(
            "  contact point jumps on the {side} wheel between y = {:.2} and {:.2} mm",
            a * 1e3,
            b * 1e3
        );
    }
    for (a, b, side) in &table.two_point {
        println!(
            "  two-point contact on the {side} wheel for y in [{:.2}, {:.2}] mm",
            a * 1e3,
            b * 1e3
        );
    }
    Ok(0)
}
