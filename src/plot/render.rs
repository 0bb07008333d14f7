//! Drawing layers with plotters into SVG or PNG (by the file extension),
//! with a bundled font so no system font library is needed.

use super::layers::{FileLayers, Layer};
use crate::io::partial::{begin, commit};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;
use thiserror::Error;

/// DejaVu Sans (Bitstream Vera licence, assets/fonts/DejaVuSans-LICENSE.txt).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid TrueType; a failure would show as
        // missing text, not a crash.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Size and title of a figure.
#[derive(Clone, Debug)]
pub struct FigureStyle {
    /// Pixels (PNG) or SVG user units.
    pub size: (u32, u32),
    /// Title over the figure.
    pub title: Option<String>,
    /// Label of the x axis (else the files' default).
    pub x_label: Option<String>,
    /// Label of the y axis (else the files' default).
    pub y_label: Option<String>,
}

impl Default for FigureStyle {
    fn default() -> Self {
        Self {
            size: (900, 600),
            title: None,
            x_label: None,
            y_label: None,
        }
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn colour(series: usize) -> RGBColor {
    PALETTE[series % PALETTE.len()]
}

/// Smallest box holding every layer, padded by 4 %.
fn bounds(files: &[FileLayers]) -> Option<((f64, f64), (f64, f64))> {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    let mut add = |px: f64, py: f64| {
        if px.is_finite() && py.is_finite() {
            x = (x.0.min(px), x.1.max(px));
            y = (y.0.min(py), y.1.max(py));
        }
    };
    for layer in files.iter().flat_map(|f| &f.layers) {
        match layer {
            Layer::Line { points, .. } | Layer::Dots { points, .. } => {
                points.iter().for_each(|&(a, b)| add(a, b))
            }
            Layer::Marker { x, y, .. } => add(*x, *y),
            Layer::Cells {
                cells, half_width, ..
            } => cells.iter().for_each(|&(a, b, _)| {
                add(a - half_width.0, b - half_width.1);
                add(a + half_width.0, b + half_width.1);
            }),
        }
    }
    if !x.0.is_finite() {
        return None;
    }
    let pad = |(low, high): (f64, f64), fraction: f64| {
        let span = high - low;
        let magnitude = low.abs().max(high.abs());
        if span > 1e-9 * magnitude && span > 1e-12 {
            (low - fraction * span, high + fraction * span)
        } else {
            // A flat line (e.g. the trivial equilibrium, zero to rounding).
            let middle = 0.5 * (low + high);
            let half = 0.1 * middle.abs().max(1e-3);
            (middle - half, middle + half)
        }
    };
    let cells_only = files
        .iter()
        .flat_map(|f| &f.layers)
        .all(|l| matches!(l, Layer::Cells { .. }));
    let fraction = if cells_only { 0.0 } else { 0.04 };
    Some((pad(x, fraction), pad(y, fraction)))
}

fn value_range(files: &[FileLayers]) -> Option<(f64, f64, String)> {
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    let mut legend = String::new();
    for layer in files.iter().flat_map(|f| &f.layers) {
        if let Layer::Cells {
            cells, legend: l, ..
        } = layer
        {
            for &(_, _, v) in cells {
                if v.is_finite() {
                    range = (range.0.min(v), range.1.max(v));
                }
            }
            legend = l.clone();
        }
    }
    if !range.0.is_finite() {
        return None;
    }
    if range.1 <= range.0 {
        range.1 = range.0 + 1e-12_f64.max(range.0.abs() * 1e-9);
    }
    Some((range.0, range.1, legend))
}

pub(crate) fn failed<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Drawing(e.to_string())
}

/// Why a figure could not be drawn.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PlotError {
    /// No file was given.
    #[error("no files to plot")]
    NoFiles,
    /// The files hold no finite point.
    #[error("nothing to plot: the files hold no finite points")]
    Empty,
    /// The output's extension names no backend.
    #[error("{}: the output must end in .svg or .png", .0.display())]
    Extension(std::path::PathBuf),
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Drawing(String),
    /// The figure could not be written where asked.
    #[error("{0}")]
    Output(String),
}

/// Draw every file's layers on `chart`; returns how many legend entries
/// were made.
fn draw_layers<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    files: &[FileLayers],
    colours: Option<&(f64, f64, String)>,
) -> Result<usize, PlotError>
where
    DB::ErrorType: 'static,
{
    let mut legends = 0;
    for (file_index, file) in files.iter().enumerate() {
        let mut labelled = false;
        for layer in &file.layers {
            match layer {
                Layer::Cells {
                    cells, half_width, ..
                } => {
                    let (low, high, _) = colours.cloned().expect("cells give a range");
                    chart
                        .draw_series(cells.iter().map(|&(cx, cy, v)| {
                            let c = ViridisRGB.get_color_normalized(v, low, high);
                            Rectangle::new(
                                [
                                    (cx - half_width.0, cy - half_width.1),
                                    (cx + half_width.0, cy + half_width.1),
                                ],
                                c.filled(),
                            )
                        }))
                        .map_err(failed)?;
                }
                Layer::Line {
                    points,
                    dashed,
                    series,
                } => {
                    let line_style = colour(*series).stroke_width(2);
                    let drawn = if *dashed {
                        chart.draw_series(DashedLineSeries::new(
                            points.iter().copied(),
                            7,
                            5,
                            line_style,
                        ))
                    } else {
                        chart.draw_series(LineSeries::new(points.iter().copied(), line_style))
                    };
                    let annotation = drawn.map_err(failed)?;
                    if !labelled && *series == file_index {
                        let c = colour(*series);
                        annotation.label(file.legend.clone()).legend(move |(x, y)| {
                            PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                        labelled = true;
                        legends += 1;
                    }
                }
                Layer::Dots { points, series } => {
                    let c = colour(*series);
                    let annotation = chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 2, c.filled())))
                        .map_err(failed)?;
                    if !labelled {
                        annotation
                            .label(file.legend.clone())
                            .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
                        labelled = true;
                        legends += 1;
                    }
                }
                Layer::Marker { x, y, label } => {
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((*x, *y))
                                + Circle::new((0, 0), 4, BLACK.filled())
                                + Text::new(label.clone(), (6, -16), ("sans-serif", 14)),
                        ))
                        .map_err(failed)?;
                }
            }
        }
    }
    Ok(legends)
}

/// The colour bar of a map's values from `low` to `high`, captioned
/// `legend`, in `area`.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    low: f64,
    high: f64,
    legend: String,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let mut bar = ChartBuilder::on(area)
        .margin_top(14)
        .margin_bottom(62)
        .margin_right(8)
        .y_label_area_size(60)
        .caption(legend, ("sans-serif", 14))
        .build_cartesian_2d(0.0..1.0, low..high)
        .map_err(failed)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(failed)?;
    let steps = 64;
    bar.draw_series((0..steps).map(|k| {
        let a = low + (high - low) * k as f64 / steps as f64;
        let b = low + (high - low) * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            ViridisRGB
                .get_color_normalized((a + b) / 2.0, low, high)
                .filled(),
        )
    }))
    .map_err(failed)?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    files: &[FileLayers],
    style: &FigureStyle,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(failed)?;
    let ((x0, x1), (y0, y1)) = bounds(files).ok_or(PlotError::Empty)?;
    let colours = value_range(files);
    let (plot_area, bar_area) = if colours.is_some() {
        let width = root.dim_in_pixel().0;
        let (left, right) = root.split_horizontally(width.saturating_sub(110));
        (left, Some(right))
    } else {
        (root.clone(), None)
    };
    let first = &files[0];
    let x_label = style
        .x_label
        .clone()
        .unwrap_or_else(|| first.x_label.clone());
    let y_label = style
        .y_label
        .clone()
        .unwrap_or_else(|| first.y_label.clone());
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(72);
    if let Some(title) = &style.title {
        builder.caption(title, ("sans-serif", 22));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(failed)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(failed)?;
    let legends = draw_layers(&mut chart, files, colours.as_ref())?;
    if legends > 1 || (legends == 1 && files.len() > 1) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(failed)?;
    }
    if let (Some(area), Some((low, high, legend))) = (bar_area, colours) {
        draw_colour_bar(&area, low, high, legend)?;
    }
    root.present().map_err(failed)
}

/// A figure that draws itself on any plotters backend.
pub(crate) trait Figure {
    /// Draw on `root` (the whole figure).
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static;
}

/// Overlaid layers of result files, styled.
struct Overlay<'a> {
    files: &'a [FileLayers],
    style: &'a FigureStyle,
}

impl Figure for Overlay<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw(root, self.files, self.style)
    }
}

/// Draw `files` (overlaid, in order) to `output`: SVG for `.svg`, PNG for
/// `.png`. Axis labels default to the first file's.
pub fn render(files: &[FileLayers], output: &Path, style: &FigureStyle) -> Result<(), PlotError> {
    if files.is_empty() {
        return Err(PlotError::NoFiles);
    }
    render_figure(&Overlay { files, style }, output, style.size)
}

/// Draw `figure` to `output` (`size` pixels or SVG units): SVG for
/// `.svg`, PNG for `.png`.
pub(crate) fn render_figure<F: Figure>(
    figure: &F,
    output: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    register_font();
    let extension = output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    // Drawn into the partial file and moved onto `output` when complete:
    // a failed plot leaves an existing figure as it was.
    let partial = begin(output).map_err(|e| PlotError::Output(e.to_string()))?;
    let drawn = match extension.as_str() {
        "svg" => figure.draw(SVGBackend::new(&partial, size).into_drawing_area()),
        "png" => figure.draw(BitMapBackend::new(&partial, size).into_drawing_area()),
        _ => return Err(PlotError::Extension(output.to_path_buf())),
    };
    match drawn {
        Ok(()) => commit(&partial, output).map_err(|e| PlotError::Output(e.to_string())),
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            Err(e)
        }
    }
}
