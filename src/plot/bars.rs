//! Horizontal bar charts: one named value per bar, the largest on top (the
//! ranked sensitivities of `bifur sensitivity`).

use super::render::{failed, render_figure, Figure, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Bars with their names, drawn top to bottom in the order given.
struct Bars<'a> {
    bars: &'a [(String, f64)],
    title: &'a str,
    value_label: &'a str,
}

/// Bars for values of either sign (positive blue, negative red), each
/// name level with its bar in a column on the left.
impl Figure for Bars<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(failed)?;
        let largest = self
            .bars
            .iter()
            .map(|(_, v)| v.abs())
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        if largest == 0.0 {
            return Err(PlotError::Empty);
        }
        let low = self.bars.iter().map(|(_, v)| *v).fold(0.0f64, f64::min);
        let high = self.bars.iter().map(|(_, v)| *v).fold(0.0f64, f64::max);
        let pad = 0.08 * (high - low);
        let count = self.bars.len() as f64;
        // Names in a column on the left, each level with its bar.
        let names_width: i32 = 300;
        let (_, plot_area) = root.split_horizontally(names_width);
        let mut chart = ChartBuilder::on(&plot_area)
            .margin(14)
            .caption(self.title, ("sans-serif", 20))
            .x_label_area_size(48)
            .y_label_area_size(4)
            .build_cartesian_2d((low - pad)..(high + pad), 0.0..count)
            .map_err(failed)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .disable_y_axis()
            .x_desc(self.value_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(failed)?;
        let blue = RGBColor(31, 119, 180);
        let red = RGBColor(214, 39, 40);
        let name_style = TextStyle::from(("sans-serif", 13).into_font())
            .pos(Pos::new(HPos::Right, VPos::Center));
        for (k, (name, value)) in self.bars.iter().enumerate() {
            let top = count - k as f64 - 0.15;
            let bottom = count - k as f64 - 0.85;
            let fill = if *value >= 0.0 { blue } else { red };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(0.0, bottom), (*value, top)],
                    fill.mix(0.8).filled(),
                )))
                .map_err(failed)?;
            let (_, level) = chart.backend_coord(&(0.0, 0.5 * (top + bottom)));
            root.draw(&Text::new(
                name.clone(),
                (names_width - 6, level),
                name_style.clone(),
            ))
            .map_err(failed)?;
        }
        root.present().map_err(failed)
    }
}

/// Draw `bars` (name, value) top to bottom as a horizontal bar chart with
/// `title` and the value axis labelled `value_label`, to `output` (SVG or
/// PNG by the extension).
pub fn render_bars(
    bars: &[(String, f64)],
    title: &str,
    value_label: &str,
    output: &Path,
) -> Result<(), PlotError> {
    if bars.is_empty() {
        return Err(PlotError::Empty);
    }
    let height = 120 + 36 * bars.len() as u32;
    render_figure(
        &Bars {
            bars,
            title,
            value_label,
        },
        output,
        (900, height),
    )
}
