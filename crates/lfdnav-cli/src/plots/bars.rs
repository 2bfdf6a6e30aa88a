//! Horizontal bar panels (training metrics, times, TR per model) and grouped bar charts.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::*;

/// How the mean lines of a bar panel are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeanLines {
    /// None.
    None,
    /// One dashed line per series across the whole panel (the mean over its categories), in the
    /// series' colour.
    PerSeries,
    /// One black dashed line across each category's group of bars (the mean over the series).
    PerCategory,
}

/// One panel of a horizontal bar chart: categories top to bottom, one bar per series each.
#[derive(Debug, Clone)]
pub struct BarPanel {
    /// Panel title.
    pub title: String,
    /// Category names, top to bottom.
    pub categories: Vec<String>,
    /// One series per bar of a category (the same series in every panel of a chart).
    pub series: Vec<Series>,
    /// Values from the paper, drawn as diamonds on the bars: same shape as `series`, NaN where
    /// the paper gives none (an empty vector: none at all).
    pub paper: Vec<Series>,
}

/// A chart of horizontal bar panels stacked top to bottom on one value axis.
#[derive(Debug, Clone)]
pub struct BarChart {
    /// Figure title.
    pub title: String,
    /// The value axis' description (say the range when it does not start at 0).
    pub value_desc: String,
    /// The value axis' range.
    pub range: (f64, f64),
    /// The panels.
    pub panels: Vec<BarPanel>,
    /// Which mean lines to draw.
    pub means: MeanLines,
    /// Decimals of the values printed at the bars' ends.
    pub digits: usize,
    /// The legend's text for the paper's values (drawn when a panel has any).
    pub paper_label: String,
}

const BAR_PX: u32 = 15;
const GROUP_GAP_PX: u32 = 10;
const PANEL_EXTRA_PX: u32 = 34 + 44;
/// Height of one mean label above a panel's bars ([`MeanLines::PerSeries`]).
const MEAN_LABEL_PX: u32 = 17;

fn mean(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The pixels above a panel's bars reserved for its mean labels.
fn mean_strip_px(chart: &BarChart, n_ser: usize) -> u32 {
    if chart.means == MeanLines::PerSeries {
        n_ser as u32 * MEAN_LABEL_PX + 6
    } else {
        0
    }
}

/// Draws `chart` as horizontal bars: category names left of the bars, values at their ends,
/// mean values above the bars or under the category names, the legend (series, means, paper) in
/// a strip under the title.
pub fn bar_chart(path: &Path, chart: &BarChart) -> Result<()> {
    let n_ser = chart.panels.iter().map(|p| p.series.len()).max().unwrap_or(1).max(1);
    let strip = mean_strip_px(chart, n_ser);
    let heights: Vec<u32> = chart
        .panels
        .iter()
        .map(|p| {
            p.categories.len().max(1) as u32 * (n_ser as u32 * BAR_PX + GROUP_GAP_PX) + PANEL_EXTRA_PX + strip
        })
        .collect();
    let width = 1100u32;
    let names: Vec<String> =
        chart.panels.first().map(|p| p.series.iter().map(|s| s.name.clone()).collect()).unwrap_or_default();
    let mut legend: Vec<(String, Mark)> =
        names.iter().enumerate().map(|(i, n)| (n.clone(), Mark::Bar(PALETTE[i % PALETTE.len()]))).collect();
    match chart.means {
        MeanLines::PerSeries => {
            legend.push(("mean of the series over the panel's bars".into(), Mark::Dashed(BLACK)))
        }
        MeanLines::PerCategory => legend.push(("mean of the group's bars".into(), Mark::Dashed(BLACK))),
        MeanLines::None => {}
    }
    if chart.panels.iter().any(|p| p.paper.iter().any(|s| s.values.iter().any(|v| v.is_finite()))) {
        legend.push((chart.paper_label.clone(), Mark::Diamond));
    }
    // The header's height and the category names' width, measured before the figure exists.
    let (legend_h, label_w) = measure(width, |area| {
        let names = chart.panels.iter().flat_map(|p| &p.categories);
        (legend_height(area, &legend, width), names.map(|c| text_width(area, c, 14)).max().unwrap_or(40) + 20)
    });
    let total = 40 + legend_h + heights.iter().sum::<u32>() + 10;
    draw_atomic(path, (width, total), |root| {
        let mut body = header(root, &chart.title, &legend, path)?;
        for (panel, &h) in chart.panels.iter().zip(&heights) {
            let (area, rest) = body.split_vertically(h);
            body = rest;
            draw_bar_panel(root, &area, chart, panel, label_w.max(60), path)?;
        }
        Ok(())
    })
}

/// A mark of a bar panel drawn after its mean lines.
enum Deferred {
    /// The paper's value.
    Diamond((i32, i32)),
    /// Text at a left-centre anchor, its colour, and whether it sits on a white box.
    Text(String, (i32, i32), RGBColor, bool),
}

/// Does the pixel span `a` overlap `b`?
fn overlaps(a: (i32, i32), b: (i32, i32)) -> bool {
    a.0 < b.1 && b.0 < a.1
}

fn draw_bar_panel(
    root: &Area<'_>,
    area: &Area<'_>,
    chart: &BarChart,
    panel: &BarPanel,
    label_w: u32,
    path: &Path,
) -> Result<()> {
    let n_cat = panel.categories.len().max(1);
    let n_ser = panel.series.len().max(1);
    let (lo, hi) = chart.range;
    // Each category occupies [ci, ci + 1): bars in its middle, in series order; the mean labels
    // (if any) live in [−pad, 0).
    let band = n_ser as f64 * BAR_PX as f64 + GROUP_GAP_PX as f64;
    let pad = mean_strip_px(chart, n_ser) as f64 / band;
    let mut c = ChartBuilder::on(area)
        .caption(&panel.title, font(17))
        .margin_left(8)
        .margin_right(90)
        .margin_top(4)
        .x_label_area_size(44)
        .y_label_area_size(label_w)
        .build_cartesian_2d(lo..hi, n_cat as f64..-pad)
        .map_err(err(path))?;
    let digits = chart.digits;
    let tick_digits = if hi - lo >= 10.0 { 0 } else { 1 };
    c.configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_desc(chart.value_desc.clone())
        .x_labels(11)
        .x_label_formatter(&|v| format!("{v:.tick_digits$}"))
        .label_style(font(13))
        .axis_desc_style(font(14))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(err(path))?;
    let bar = BAR_PX as f64 / band;
    let top = GROUP_GAP_PX as f64 / band / 2.0;
    let bar_y = |ci: usize, si: usize| ci as f64 + top + si as f64 * bar;
    // The values and the paper's marks are drawn last, over the mean lines.
    let mut deferred = Vec::new();
    for (si, s) in panel.series.iter().enumerate() {
        let colour = PALETTE[si % PALETTE.len()];
        for (ci, &v) in s.values.iter().enumerate().filter(|(_, v)| v.is_finite()) {
            let y0 = bar_y(ci, si);
            c.draw_series(std::iter::once(Rectangle::new(
                [(lo, y0 + bar * 0.08), (v.clamp(lo, hi), y0 + bar * 0.92)],
                colour.filled(),
            )))
            .map_err(err(path))?;
            let (x0, _) = c.backend_coord(&(lo, 0.0));
            let (px, py) = c.backend_coord(&(v.clamp(lo, hi), y0 + bar / 2.0));
            let text = format!("{v:.digits$}");
            let w = text_width(root, &text, 12) as i32;
            // The paper's value on this bar: a diamond and its number.
            let paper = panel.paper.get(si).and_then(|p| p.values.get(ci)).copied().filter(|p| p.is_finite());
            let mut taken = None;
            if let Some(p) = paper {
                let (dx, _) = c.backend_coord(&(p.clamp(lo, hi), 0.0));
                deferred.push(Deferred::Diamond((dx, py)));
                let note = format!("paper {p}");
                let nw = text_width(root, &note, 12) as i32;
                deferred.push(Deferred::Text(note, (dx + 10, py), BLACK, true));
                taken = Some((dx - 9, dx + 10 + nw));
            }
            // Our value: after the bar's end, or inside it (white) when the paper's mark is
            // there, or after the paper's mark.
            let outside = (px + 4, px + 4 + w);
            let inside = (px - 4 - w, px - 4);
            let (at, colour, boxed) = match taken {
                Some(t) if overlaps(outside, t) && inside.0 > x0 + 2 && !overlaps(inside, t) => {
                    (inside.0, WHITE, false)
                }
                Some(t) if overlaps(outside, t) => (t.1 + 6, BLACK, true),
                _ => (outside.0, BLACK, true),
            };
            deferred.push(Deferred::Text(text, (at, py), colour, boxed));
        }
    }
    let dashed =
        |c: &mut ChartContext<'_, BitMapBackend<'_>, _>, x: f64, y0: f64, y1: f64, colour: RGBColor| {
            let n = (8 * n_cat).max(16);
            let pts: Vec<PathElement<(f64, f64)>> = (0..n)
                .filter(|k| k % 2 == 0)
                .map(|k| {
                    let a = y0 + (y1 - y0) * k as f64 / n as f64;
                    let b = y0 + (y1 - y0) * (k + 1) as f64 / n as f64;
                    PathElement::new(vec![(x, a), (x, b)], colour.stroke_width(2))
                })
                .collect();
            c.draw_series(pts).map(|_| ())
        };
    let (mid, _) = c.backend_coord(&((lo + hi) / 2.0, 0.0));
    match chart.means {
        MeanLines::None => {}
        MeanLines::PerSeries => {
            for (si, s) in panel.series.iter().enumerate() {
                if let Some(m) = mean(s.values.iter().copied()) {
                    let colour = PALETTE[si % PALETTE.len()];
                    dashed(&mut c, m.clamp(lo, hi), -pad, n_cat as f64, colour).map_err(err(path))?;
                    // The mean's value above the bars, one line per series, beside its line.
                    let (px, py) = c.backend_coord(&(m.clamp(lo, hi), -pad));
                    let y = py + 3 + (MEAN_LABEL_PX * si as u32) as i32;
                    let text = format!("mean {}: {m:.digits$}", s.name);
                    let w = text_width(root, &text, 12) as i32;
                    let x = if px < mid { px + 5 } else { px - 5 - w };
                    deferred.push(Deferred::Text(text, (x, y + 7), colour, true));
                }
            }
        }
        MeanLines::PerCategory => {
            for ci in 0..panel.categories.len() {
                if let Some(m) = mean(panel.series.iter().filter_map(|s| s.values.get(ci).copied())) {
                    dashed(
                        &mut c,
                        m.clamp(lo, hi),
                        ci as f64 + top * 0.3,
                        ci as f64 + 1.0 - top * 0.3,
                        BLACK,
                    )
                    .map_err(err(path))?;
                    // The mean's value under the category's name.
                    let (px, py) = c.backend_coord(&(lo, ci as f64 + 0.5));
                    root.draw(&Text::new(
                        format!("mean {m:.digits$}"),
                        (px - 8, py + 10),
                        font(13).pos(Pos::new(HPos::Right, VPos::Center)),
                    ))
                    .map_err(err(path))?;
                }
            }
        }
    }
    for d in deferred {
        match d {
            Deferred::Diamond(at) => draw_mark(root, Mark::Diamond, at, path)?,
            Deferred::Text(text, at, colour, boxed) => {
                if boxed {
                    let (w, h) = root.estimate_text_size(&text, &font(12)).map_err(err(path))?;
                    root.draw(&Rectangle::new(
                        [(at.0 - 1, at.1 - h as i32 / 2 - 1), (at.0 + w as i32 + 1, at.1 + h as i32 / 2 + 1)],
                        WHITE.filled(),
                    ))
                    .map_err(err(path))?;
                }
                root.draw(&Text::new(
                    text,
                    at,
                    font(12).color(&colour).pos(Pos::new(HPos::Left, VPos::Center)),
                ))
                .map_err(err(path))?;
            }
        }
    }
    // Category names, horizontal, right-aligned left of their bars (above the mean, if any).
    let shift = if chart.means == MeanLines::PerCategory { -9 } else { 0 };
    for (ci, name) in panel.categories.iter().enumerate() {
        let (px, py) = c.backend_coord(&(lo, ci as f64 + 0.5));
        root.draw(&Text::new(
            name.clone(),
            (px - 8, py + shift),
            font(14).pos(Pos::new(HPos::Right, VPos::Center)),
        ))
        .map_err(err(path))?;
    }
    Ok(())
}

/// A grouped bar chart: one group per category, one bar per series; the legend above the plot,
/// the category names under their groups (horizontal when they fit, else rotated, below the axis).
pub fn grouped_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[Series],
    y_max: Option<f64>,
) -> Result<()> {
    let n_cat = categories.len().max(1);
    let n_ser = series.len().max(1);
    let top = y_max.unwrap_or_else(|| {
        series.iter().flat_map(|s| s.values.iter().copied()).filter(|v| v.is_finite()).fold(0.0, f64::max)
            * 1.1
    });
    let top = if top > 0.0 { top } else { 1.0 };
    let width = (160 + n_cat * (n_ser * 14 + 16)).clamp(640, 2400) as u32;
    let legend: Vec<(String, Mark)> = series
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.clone(), Mark::Bar(PALETTE[i % PALETTE.len()])))
        .collect();
    draw_atomic(path, (width, 600), |root| {
        let body = header(root, title, &legend, path)?;
        let group_px = (width as f64 - 90.0) / n_cat as f64;
        let widest = categories.iter().map(|c| text_width(root, c, 13)).max().unwrap_or(0);
        let rotate = widest as f64 > group_px - 6.0;
        let label_h = if rotate { widest + 16 } else { 30 };
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(label_h)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..n_cat as f64, 0f64..top)
            .map_err(err(path))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(y_label)
            .label_style(font(13))
            .draw()
            .map_err(err(path))?;
        let slot = 0.8 / n_ser as f64;
        for (si, s) in series.iter().enumerate() {
            let colour = PALETTE[si % PALETTE.len()];
            chart
                .draw_series(s.values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(ci, &v)| {
                    let x0 = ci as f64 + 0.1 + si as f64 * slot;
                    Rectangle::new([(x0, 0.0), (x0 + slot * 0.92, v.min(top))], colour.filled())
                }))
                .map_err(err(path))?;
        }
        for (ci, name) in categories.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(ci as f64 + 0.5, 0.0));
            let style = if rotate {
                // Rotated a quarter turn, the text runs upwards from its anchor: the anchor sits
                // a text width below the axis so the name ends just under it.
                let w = text_width(root, name, 13) as i32;
                root.draw(&Text::new(
                    name.clone(),
                    (px - 7, py + 8 + w),
                    ("sans-serif", 13).into_font().transform(FontTransform::Rotate270).color(&BLACK),
                ))
            } else {
                root.draw(&Text::new(
                    name.clone(),
                    (px, py + 6),
                    font(13).pos(Pos::new(HPos::Center, VPos::Top)),
                ))
            };
            style.map_err(err(path))?;
        }
        Ok(())
    })
}
