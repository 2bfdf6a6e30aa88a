//! Line charts: TR against a swept parameter.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use super::*;

/// A tick's label: the value to 6 decimals at most, without the float noise of the tick's
/// arithmetic (`0.15000000000000002` is `0.15`).
pub(super) fn tick_label(x: f64) -> String {
    let rounded = (x * 1e6).round() / 1e6;
    format!("{}", if rounded == 0.0 { 0.0 } else { rounded })
}

/// A line chart of several series over shared x values.
#[allow(dead_code)] // drawn by the commands beyond the paper (DAgger rounds, robustness)
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    xs: &[f64],
    series: &[Series],
) -> Result<()> {
    let (x0, x1) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let (x0, x1) = if x0 < x1 { (x0, x1) } else { (x0 - 1.0, x0 + 1.0) };
    let legend: Vec<(String, Mark)> = series
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.clone(), Mark::Line(PALETTE[i % PALETTE.len()], 1.0, 2)))
        .collect();
    draw_atomic(path, (900, 580), |root| {
        let body = header(root, title, &legend, path)?;
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0f64..105f64)
            .map_err(err(path))?;
        // Whole-number x values (rounds, counts) get one whole-number tick each.
        let whole = xs.iter().all(|x| x.fract() == 0.0) && x1 - x0 <= 20.0;
        let ticks = if whole { (x1 - x0) as usize + 1 } else { 10 };
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_labels(ticks)
            .x_label_formatter(&|x| if whole { format!("{x:.0}") } else { tick_label(*x) })
            .label_style(font(13))
            .draw()
            .map_err(err(path))?;
        for (si, s) in series.iter().enumerate() {
            let colour = PALETTE[si % PALETTE.len()];
            let pts: Vec<(f64, f64)> =
                xs.iter().copied().zip(s.values.iter().copied()).filter(|(_, y)| y.is_finite()).collect();
            chart.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2))).map_err(err(path))?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled()))).map_err(err(path))?;
        }
        Ok(())
    })
}
