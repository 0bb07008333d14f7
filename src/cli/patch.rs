//! `bifur patch`: the non-Hertzian contact patch of one wheel at one
//! lateral wheelset displacement, from the profiles, beside Hertz's ellipse.

use super::common::finite_number;
use super::geometry::TrackArgs;
use anyhow::{anyhow, bail, Context, Result};
use bifur::io::patch::{write_patch, PatchRequest};
use bifur::rail::hertz::Material;
use bifur::rail::patch::contact_patch;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Wheel {
    Right,
    Left,
}

#[derive(Args, Debug)]
pub struct PatchArgs {
    #[command(flatten)]
    pub track: TrackArgs,
    /// Lateral wheelset displacement [mm] (positive towards the right rail).
    #[arg(value_parser = finite_number, long, allow_hyphen_values = true)]
    pub y: f64,
    /// Normal force on the wheel [N].
    #[arg(value_parser = finite_number, long = "N")]
    pub normal_force: f64,
    /// Which wheel (the left at y is the right at −y, mirrored).
    #[arg(long, value_enum, default_value_t = Wheel::Right)]
    pub side: Wheel,
    /// Elements across the patch's possible extent, in each direction (the
    /// dense QP's time grows with their number to the sixth power).
    #[arg(long, default_value_t = 24)]
    pub elements: usize,
    /// Output: .json (bifur.patch/1, plots with `bifur plot`) or .csv
    /// (x, t, separation, pressure [m, m, m, Pa]; t lateral in the contact
    /// plane towards the field side; separation empty where left out).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: PatchArgs) -> Result<i32> {
    if !args.y.is_finite() {
        bail!("--y {} must be a finite displacement in mm", args.y);
    }
    let (wheel, rail, setup) = args.track.load()?;
    let y = match args.side {
        Wheel::Right => args.y * 1e-3,
        Wheel::Left => -args.y * 1e-3,
    };
    let material = Material::default();
    let started = std::time::Instant::now();
    let patch = contact_patch(
        &wheel,
        &rail,
        &setup,
        y,
        args.normal_force,
        &material,
        args.elements,
    )
    .map_err(|e| anyhow!("{e}"))?;
    let seconds = started.elapsed().as_secs_f64();
    let c = &patch.contact;
    let side = match args.side {
        Wheel::Right => "right",
        Wheel::Left => "left",
    };
    println!(
        "{side} wheel at y = {:.3} mm: wheel s = {:.3} mm, rail s = {:.3} mm, contact angle {:.5} rad, rolling radius {:.3} mm",
        args.y,
        c.wheel_position * 1e3,
        c.rail_position * 1e3,
        c.contact_angle,
        c.rolling_radius * 1e3
    );
    println!(
        "  profile curvatures at the contact point: wheel {:.3} 1/m, rail {:.3} 1/m",
        c.wheel_curvature, c.rail_curvature
    );
    match &patch.hertz {
        Some(h) => println!(
            "  Hertz:        a = {:.3} mm, b = {:.3} mm, area {:.2} mm², peak {:.1} MPa, approach {:.3} µm",
            h.a * 1e3,
            h.b * 1e3,
            std::f64::consts::PI * h.a * h.b * 1e6,
            h.peak_pressure * 1e-6,
            h.approach * 1e6
        ),
        None => println!("  Hertz:        none (the profiles conform at the contact point)"),
    }
    let s = &patch.solution;
    let candidates = patch.separation.iter().filter(|h| h.is_finite()).count();
    println!(
        "  non-Hertzian: area {:.2} mm², peak {:.1} MPa, approach {:.3} µm; loaded over t = [{:.3}, {:.3}] mm, x = ±{:.3} mm",
        s.contact_area * 1e6,
        s.peak_pressure * 1e-6,
        s.approach * 1e6,
        patch.lateral_extent.0 * 1e3,
        patch.lateral_extent.1 * 1e3,
        patch.longitudinal_half_length * 1e3
    );
    println!(
        "  grid {} × {} elements of {:.3} × {:.3} mm, {candidates} of them can touch; {seconds:.2} s",
        patch.grid.nx,
        patch.grid.ny,
        patch.grid.element().0 * 1e3,
        patch.grid.element().1 * 1e3
    );
    if let Some(h) = &patch.hertz {
        let (dx, dy) = patch.grid.element();
        if dx > 0.5 * h.a || dy > 0.5 * h.b {
            println!(
                "  note: elements of {:.3} × {:.3} mm are coarse against Hertz's semi-axes (the patch reaches well beyond Hertz's ellipse: a second contact or conformal profiles): raise --elements to resolve the main patch",
                dx * 1e3,
                dy * 1e3
            );
        }
    }
    if let Some(path) = &args.output {
        let request = PatchRequest {
            y: args.y * 1e-3,
            side,
            normal_force: args.normal_force,
            command: &super::command_line(),
        };
        write_patch(path, &patch, &request)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(0)
}
