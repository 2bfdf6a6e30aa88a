//! Figures drawn with `plotters`: horizontal bar panels (training metrics, times, TR per model),
//! grouped bar charts, line charts (TR against a swept parameter), sheets of maps with paths
//! and markers, and the picture of what the robot senses from one pose.
//!
//! Every figure keeps its legend outside the data (a strip under the title) and its labels
//! horizontal beside or under the bars, so nothing is printed over a bar or a path.

use std::path::Path;
use std::sync::Once;

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The embedded font is valid TTF; failure would only lose text, never data.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The colours of the series, in order (matplotlib's first eight).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// One named series of values, one per category.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Values, one per category (bar chart) or per x (line chart); NaN = no value.
    pub values: Vec<f64>,
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> anyhow::Error + '_ {
    move |e| anyhow!("cannot draw {}: {e:?}", path.display())
}

fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font()).color(&BLACK)
}

/// Renders into memory and writes the PNG through the atomic writer (a temporary file beside
/// `path`, renamed into place).
fn draw_atomic(path: &Path, size: (u32, u32), draw: impl FnOnce(&Area<'_>) -> Result<()>) -> Result<()> {
    register_font();
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(err(path))?;
        draw(&root)?;
        root.present().map_err(err(path))?;
    }
    lfdnav::core::io::png::write_rgb(path, &pixels, size.0 as usize, size.1 as usize)?;
    Ok(())
}

/// How an entry of a legend is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Mark {
    /// A filled box (a bar).
    Bar(RGBColor),
    /// A line of a colour, opacity and width.
    Line(RGBColor, f64, u32),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled dot.
    Dot(RGBColor),
    /// A black-edged diamond (a value from the paper).
    Diamond,
    /// A cross (where a path ended).
    Cross(RGBColor),
}

const LEGEND_ROW: u32 = 24;

/// The text width of `s` at `size` pixels (an estimate when the font cannot measure it).
fn text_width(area: &Area<'_>, s: &str, size: u32) -> u32 {
    area.estimate_text_size(s, &font(size)).map(|(w, _)| w).unwrap_or(s.chars().count() as u32 * size / 2)
}

fn legend_layout(area: &Area<'_>, entries: &[(String, Mark)], width: u32) -> Vec<(i32, i32)> {
    let (mut x, mut y) = (12i32, 0i32);
    entries
        .iter()
        .map(|(label, _)| {
            let w = 30 + text_width(area, label, 14) as i32 + 22;
            if x > 12 && x + w > width as i32 - 12 {
                x = 12;
                y += LEGEND_ROW as i32;
            }
            let at = (x, y);
            x += w;
            at
        })
        .collect()
}

/// The height a legend strip of `entries` needs at `width` pixels.
fn legend_height(area: &Area<'_>, entries: &[(String, Mark)], width: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let last = legend_layout(area, entries, width).last().map_or(0, |p| p.1) as u32;
    last + LEGEND_ROW + 6
}

/// Draws a legend strip: the entries left to right, wrapping, on their own area (never over data).
fn draw_legend(area: &Area<'_>, entries: &[(String, Mark)], path: &Path) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    for ((label, mark), (x, y)) in entries.iter().zip(legend_layout(area, entries, w)) {
        let cy = y + LEGEND_ROW as i32 / 2;
        draw_mark(area, *mark, (x + 12, cy), path)?;
        area.draw(&Text::new(label.clone(), (x + 30, cy), font(14).pos(Pos::new(HPos::Left, VPos::Center))))
            .map_err(err(path))?;
    }
    Ok(())
}

fn draw_mark(area: &Area<'_>, mark: Mark, (x, y): (i32, i32), path: &Path) -> Result<()> {
    let e = err(path);
    match mark {
        Mark::Bar(c) => area.draw(&Rectangle::new([(x - 9, y - 6), (x + 9, y + 6)], c.filled())).map_err(e),
        Mark::Line(c, a, w) => {
            area.draw(&PathElement::new(vec![(x - 11, y), (x + 11, y)], c.mix(a).stroke_width(w))).map_err(e)
        }
        Mark::Dashed(c) => {
            for dx in [-11, -3, 5] {
                area.draw(&PathElement::new(vec![(x + dx, y), (x + dx + 5, y)], c.stroke_width(2)))
                    .map_err(&e)?;
            }
            Ok(())
        }
        Mark::Dot(c) => area.draw(&Circle::new((x, y), 6, c.filled())).map_err(e),
        Mark::Diamond => {
            let pts = vec![(x, y - 7), (x + 7, y), (x, y + 7), (x - 7, y)];
            area.draw(&Polygon::new(pts.clone(), WHITE.filled())).map_err(&e)?;
            let mut ring = pts;
            ring.push((x, y - 7));
            area.draw(&PathElement::new(ring, BLACK.stroke_width(2))).map_err(e)
        }
        Mark::Cross(c) => area.draw(&Cross::new((x, y), 6, c.stroke_width(3))).map_err(e),
    }
}

/// A header: the title, centred, and a legend strip under it. Returns the area left below.
fn header<'a>(root: &Area<'a>, title: &str, legend: &[(String, Mark)], path: &Path) -> Result<Area<'a>> {
    let (w, _) = root.dim_in_pixel();
    let lh = legend_height(root, legend, w);
    let (head, body) = root.split_vertically(40 + lh);
    // The title's font shrinks until the title fits the width.
    let size = (12..=22).rev().find(|&s| text_width(root, title, s) + 20 <= w).unwrap_or(12);
    head.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 20),
        font(size).pos(Pos::new(HPos::Center, VPos::Center)),
    ))
    .map_err(err(path))?;
    let (_, strip) = head.split_vertically(40);
    draw_legend(&strip, legend, path)?;
    Ok(body)
}

/// Runs `f` on a scratch drawing area `width` pixels wide (to measure text before the figure's
/// size is known).
fn measure<T>(width: u32, f: impl FnOnce(&Area<'_>) -> T) -> T {
    register_font();
    let mut buf = vec![0u8; (width * 4 * 3) as usize];
    let area = BitMapBackend::with_buffer(&mut buf, (width, 4)).into_drawing_area();
    f(&area)
}

/// An axis range for percentages that shows their differences: from a multiple of 5 at least
/// 3 points under the smallest value (0 when that is under 10) to 100.
pub fn percent_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let min = values.into_iter().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
    if !min.is_finite() {
        return (0.0, 100.0);
    }
    let lo = ((min - 3.0) / 5.0).floor() * 5.0;
    (if lo < 10.0 { 0.0 } else { lo.min(95.0) }, 100.0)
}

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

/// A tick's label: the value to 6 decimals at most, without the float noise of the tick's
/// arithmetic (`0.15000000000000002` is `0.15`).
fn tick_label(x: f64) -> String {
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

/// A path drawn on a map panel.
#[derive(Debug, Clone)]
pub struct MapPath {
    /// Cells visited, in order (drawn through their centres).
    pub cells: Vec<(i32, i32)>,
    /// Colour.
    pub colour: RGBColor,
    /// Opacity, 0..1.
    pub alpha: f64,
    /// Line width in pixels.
    pub width: u32,
}

/// A marker on a map panel.
#[derive(Debug, Clone)]
pub struct MapMarker {
    /// The cell it marks.
    pub cell: (i32, i32),
    /// How it is drawn: [`Mark::Dot`], [`Mark::Cross`] or [`Mark::Bar`] (a square).
    pub mark: Mark,
    /// Text beside it (empty: none).
    pub label: String,
}

/// One panel of a map sheet: a map (row-major, `true` = blocked), paths and markers; a panel
/// without a map (`width == 0`) shows only its title and `note`.
#[derive(Debug, Clone)]
pub struct MapPanel {
    /// Panel title.
    pub title: String,
    /// Map width in cells.
    pub width: usize,
    /// Map height in cells.
    pub height: usize,
    /// Row-major cells, `true` = obstacle.
    pub blocked: Vec<bool>,
    /// Paths, drawn in order (the first underneath).
    pub paths: Vec<MapPath>,
    /// Markers, drawn over the paths.
    pub markers: Vec<MapMarker>,
    /// A note in place of the map when there is none.
    pub note: String,
}

/// A sheet of map panels, `columns` per row, with one legend strip under the title.
pub fn map_sheet(
    path: &Path,
    title: &str,
    panels: &[MapPanel],
    columns: usize,
    legend: &[(String, Mark)],
) -> Result<()> {
    let columns = columns.max(1).min(panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let cell_px = 400u32;
    let width = (cell_px * columns as u32).max(800);
    let legend_h = measure(width, |area| legend_height(area, legend, width));
    draw_atomic(path, (width, (cell_px + 30) * rows as u32 + 40 + legend_h), |root| {
        let body = header(root, title, legend, path)?;
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_map_panel(area, panel, path)?;
        }
        Ok(())
    })
}

/// Draws `title` on top of `area` and returns the largest box of width/height `aspect` under it,
/// centred (so that a map's cells are as wide as they are high).
fn titled_box<'a>(area: &Area<'a>, title: &str, aspect: f64, path: &Path) -> Result<Area<'a>> {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 14),
        font(15).pos(Pos::new(HPos::Center, VPos::Center)),
    ))
    .map_err(err(path))?;
    let (avail_w, avail_h) = (w.saturating_sub(16) as f64, h.saturating_sub(40) as f64);
    let (bw, bh) =
        if avail_w / avail_h > aspect { (avail_h * aspect, avail_h) } else { (avail_w, avail_w / aspect) };
    let (bw, bh) = (bw as u32, bh as u32);
    let left = (w - bw) / 2;
    Ok(area.margin(30, h.saturating_sub(30 + bh), left, w.saturating_sub(left + bw)))
}

fn draw_map_panel(area: &Area<'_>, panel: &MapPanel, path: &Path) -> Result<()> {
    if panel.width == 0 {
        let (w, h) = area.dim_in_pixel();
        area.draw(&Text::new(
            panel.title.clone(),
            (w as i32 / 2, 16),
            font(15).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(err(path))?;
        area.draw(&Rectangle::new(
            [(30, 34), (w as i32 - 30, h as i32 - 10)],
            RGBColor(200, 200, 200).stroke_width(1),
        ))
        .map_err(err(path))?;
        area.draw(&Text::new(
            panel.note.clone(),
            (w as i32 / 2, h as i32 / 2),
            font(15).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(err(path))?;
        return Ok(());
    }
    let sub = titled_box(area, &panel.title, panel.width as f64 / panel.height.max(1) as f64, path)?;
    let mut chart = ChartBuilder::on(&sub)
        .build_cartesian_2d(0f64..panel.width as f64, panel.height as f64..0f64)
        .map_err(err(path))?;
    draw_cells(&mut chart, panel.width, panel.height, &panel.blocked, path)?;
    for p in &panel.paths {
        let pts: Vec<(f64, f64)> = p.cells.iter().map(|&(x, y)| (x as f64 + 0.5, y as f64 + 0.5)).collect();
        chart
            .draw_series(LineSeries::new(pts, p.colour.mix(p.alpha).stroke_width(p.width)))
            .map_err(err(path))?;
    }
    let origin = area.get_base_pixel();
    for m in &panel.markers {
        let (px, py) = chart.backend_coord(&(m.cell.0 as f64 + 0.5, m.cell.1 as f64 + 0.5));
        let at = (px - origin.0, py - origin.1);
        draw_mark(area, m.mark, at, path)?;
        if !m.label.is_empty() {
            // The label on the side of the marker towards the map's centre, so that it stays
            // inside the map.
            let right = m.cell.0 as f64 + 0.5 > panel.width as f64 / 2.0;
            let low = m.cell.1 as f64 + 0.5 > panel.height as f64 / 2.0;
            let (x, hp) = if right { (at.0 - 9, HPos::Right) } else { (at.0 + 9, HPos::Left) };
            let (y, vp) = if low { (at.1 - 7, VPos::Bottom) } else { (at.1 + 7, VPos::Top) };
            area.draw(&Text::new(m.label.clone(), (x, y), font(14).pos(Pos::new(hp, vp))))
                .map_err(err(path))?;
        }
    }
    Ok(())
}

type MapChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw_cells(
    chart: &mut MapChart<'_, '_>,
    width: usize,
    height: usize,
    blocked: &[bool],
    path: &Path,
) -> Result<()> {
    chart
        .draw_series(blocked.iter().enumerate().filter(|(_, &b)| b).map(|(i, _)| {
            let (x, y) = ((i % width) as f64, (i / width) as f64);
            Rectangle::new([(x, y), (x + 1.0, y + 1.0)], RGBColor(40, 40, 40).filled())
        }))
        .map_err(err(path))?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, 0.0), (width as f64, height as f64)],
            BLACK.stroke_width(1),
        )))
        .map_err(err(path))?;
    Ok(())
}

/// `text` centred on `at`, on a white box (readable over obstacles and lines).
fn boxed_text(area: &Area<'_>, text: &str, at: (i32, i32), colour: RGBColor, path: &Path) -> Result<()> {
    let (w, h) = area.estimate_text_size(text, &font(14)).map_err(err(path))?;
    let (hw, hh) = (w as i32 / 2 + 3, h as i32 / 2 + 2);
    area.draw(&Rectangle::new([(at.0 - hw, at.1 - hh), (at.0 + hw, at.1 + hh)], WHITE.mix(0.85).filled()))
        .map_err(err(path))?;
    area.draw(&Text::new(
        text.to_string(),
        at,
        font(14).color(&colour).pos(Pos::new(HPos::Center, VPos::Center)),
    ))
    .map_err(err(path))?;
    Ok(())
}

/// What the robot senses from one pose: the input of [`sensing_figure`].
#[derive(Debug, Clone)]
pub struct SensingScene {
    /// Figure title.
    pub title: String,
    /// Map width in cells.
    pub width: usize,
    /// Map height in cells.
    pub height: usize,
    /// Row-major cells, `true` = obstacle.
    pub blocked: Vec<bool>,
    /// The robot's cell.
    pub robot: (i32, i32),
    /// The robot's heading angle in radians, counter-clockwise from East on screen.
    pub heading: f64,
    /// Sonar `i`'s direction angle (radians, as `heading`) and its measured range, `i` = 1..8.
    pub rays: [(f64, f32); 8],
    /// The sonars' maximum range R.
    pub max_range: f32,
    /// The goal cell.
    pub goal: (i32, i32),
    /// GR, the goal region 0..7.
    pub gr: u8,
    /// DG, the sonar 1..8 that sees the goal, 0 when none does.
    pub dg: u8,
    /// DR, the distance to the goal in cells.
    pub dr: f32,
}

/// The picture of the paper's Figures 1–2: the map with the robot (left) and, zoomed in around
/// it (right), its 8 sonar rays to their measured ranges, the 8 goal regions GR, the region that
/// holds the goal, the sonar that sees it (DG) and the distance DR.
pub fn sensing_figure(path: &Path, s: &SensingScene) -> Result<()> {
    let legend = vec![
        ("sonar ray to its reading (d1..d8)".to_string(), Mark::Line(RED, 1.0, 2)),
        (format!("sonar {} sees the goal (DG = {})", s.dg, s.dg), Mark::Line(PALETTE[2], 1.0, 4)),
        (format!("goal region GR = {}", s.gr), Mark::Bar(RGBColor(255, 236, 150))),
        (format!("DR = {:.2} cells to the goal", s.dr), Mark::Dashed(PALETTE[0])),
        ("robot (arrow: heading)".into(), Mark::Dot(PALETTE[0])),
        ("goal".into(), Mark::Bar(PALETTE[3])),
    ];
    let legend: Vec<_> =
        legend.into_iter().enumerate().filter(|(i, _)| *i != 1 || s.dg != 0).map(|(_, e)| e).collect();
    let readings = format!(
        "observation: d1..d8 = {}   GR = {}   DG = {}   DR = {:.2}   (R = {})",
        s.rays.iter().map(|r| format!("{:.2}", r.1)).collect::<Vec<_>>().join(", "),
        s.gr,
        s.dg,
        s.dr,
        s.max_range
    );
    let width = 1360u32;
    let legend_h = measure(width, |area| legend_height(area, &legend, width));
    draw_atomic(path, (width, 40 + legend_h + 680 + 40), |root| {
        let body = header(root, &s.title, &legend, path)?;
        let (panels, foot) = body.split_vertically(680);
        foot.draw(&Text::new(
            readings.clone(),
            (width as i32 / 2, 16),
            font(15).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(err(path))?;
        let (left, right) = panels.split_horizontally(width / 2);
        // Left: the whole map, the robot, the goal and the zoomed window.
        let r = s.max_range as f64 + 3.4;
        let (cx, cy) = (s.robot.0 as f64 + 0.5, s.robot.1 as f64 + 0.5);
        let (zx0, zx1) = ((cx - r).max(0.0), (cx + r).min(s.width as f64));
        let (zy0, zy1) = ((cy - r).max(0.0), (cy + r).min(s.height as f64));
        {
            let sub = titled_box(
                &left,
                "the map (the box is the view on the right)",
                s.width as f64 / s.height.max(1) as f64,
                path,
            )?;
            let mut chart = ChartBuilder::on(&sub)
                .build_cartesian_2d(0f64..s.width as f64, s.height as f64..0f64)
                .map_err(err(path))?;
            draw_cells(&mut chart, s.width, s.height, &s.blocked, path)?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(zx0, zy0), (zx1, zy1)],
                    PALETTE[0].stroke_width(2),
                )))
                .map_err(err(path))?;
            let g = (s.goal.0 as f64 + 0.5, s.goal.1 as f64 + 0.5);
            chart
                .draw_series(std::iter::once(Circle::new((cx, cy), 5, PALETTE[0].filled())))
                .map_err(err(path))?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(g.0 - 0.5, g.1 - 0.5), (g.0 + 0.5, g.1 + 0.5)],
                    PALETTE[3].filled(),
                )))
                .map_err(err(path))?;
        }
        // Right: a square window of side 2r around the robot (outside the map drawn grey).
        let side = 2.0 * r;
        let (wx0, wy0) = (cx - r, cy - r);
        let sub = titled_box(&right, "around the robot (grey: outside the map, an obstacle)", 1.0, path)?;
        let mut chart =
            ChartBuilder::on(&sub).build_cartesian_2d(wx0..wx0 + side, wy0 + side..wy0).map_err(err(path))?;
        let (x_lo, x_hi) = (wx0.floor().max(0.0) as usize, ((wx0 + side).ceil() as usize).min(s.width));
        let (y_lo, y_hi) = (wy0.floor().max(0.0) as usize, ((wy0 + side).ceil() as usize).min(s.height));
        // Grid lines of the cells, then the obstacles.
        let grid_style = RGBColor(225, 225, 225).stroke_width(1);
        for x in x_lo..=x_hi {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x as f64, y_lo as f64), (x as f64, y_hi as f64)],
                    grid_style,
                )))
                .map_err(err(path))?;
        }
        for y in y_lo..=y_hi {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x_lo as f64, y as f64), (x_hi as f64, y as f64)],
                    grid_style,
                )))
                .map_err(err(path))?;
        }
        chart
            .draw_series(
                (y_lo..y_hi)
                    .flat_map(|y| (x_lo..x_hi).map(move |x| (x, y)))
                    .filter(|&(x, y)| s.blocked[y * s.width + x])
                    .map(|(x, y)| {
                        Rectangle::new(
                            [(x as f64, y as f64), (x as f64 + 1.0, y as f64 + 1.0)],
                            RGBColor(40, 40, 40).filled(),
                        )
                    }),
            )
            .map_err(err(path))?;
        // Outside the map counts as obstacle.
        let hatch = RGBColor(120, 120, 120).filled();
        for (a, b) in [
            ((wx0, wy0), (0.0, wy0 + side)),
            ((s.width as f64, wy0), (wx0 + side, wy0 + side)),
            ((wx0, wy0), (wx0 + side, 0.0)),
            ((wx0, s.height as f64), (wx0 + side, wy0 + side)),
        ] {
            if a.0 < b.0 && a.1 < b.1 {
                chart.draw_series(std::iter::once(Rectangle::new([a, b], hatch))).map_err(err(path))?;
            }
        }
        let dir = |angle: f64| (angle.cos(), -angle.sin());
        let at = |angle: f64, d: f64| (cx + d * dir(angle).0, cy + d * dir(angle).1);
        // The goal region: the 45° sector around the goal's bearing, shaded.
        let gr_angle = s.heading + s.gr as f64 * std::f64::consts::FRAC_PI_4;
        let sector_r = s.max_range as f64 + 1.0;
        let mut wedge = vec![(cx, cy)];
        for k in 0..=16 {
            let a = gr_angle - std::f64::consts::FRAC_PI_8 + k as f64 * std::f64::consts::FRAC_PI_4 / 16.0;
            wedge.push(at(a, sector_r));
        }
        chart
            .draw_series(std::iter::once(Polygon::new(wedge, RGBColor(255, 236, 150).mix(0.75).filled())))
            .map_err(err(path))?;
        // The sector boundaries and the range circle R, light.
        let light = RGBColor(170, 170, 170).stroke_width(1);
        for k in 0..8 {
            let a = s.heading + std::f64::consts::FRAC_PI_8 + k as f64 * std::f64::consts::FRAC_PI_4;
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(cx, cy), at(a, sector_r)], light)))
                .map_err(err(path))?;
        }
        let circle: Vec<(f64, f64)> =
            (0..=96).map(|k| at(k as f64 * std::f64::consts::TAU / 96.0, s.max_range as f64)).collect();
        chart.draw_series(std::iter::once(PathElement::new(circle, light))).map_err(err(path))?;
        // DR: the dashed segment to the goal.
        let g = (s.goal.0 as f64 + 0.5, s.goal.1 as f64 + 0.5);
        let n = 30;
        chart
            .draw_series((0..n).filter(|k| k % 2 == 0).map(|k| {
                let t0 = k as f64 / n as f64;
                let t1 = (k + 1) as f64 / n as f64;
                PathElement::new(
                    vec![
                        (cx + (g.0 - cx) * t0, cy + (g.1 - cy) * t0),
                        (cx + (g.0 - cx) * t1, cy + (g.1 - cy) * t1),
                    ],
                    PALETTE[0].stroke_width(2),
                )
            }))
            .map_err(err(path))?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(g.0 - 0.5, g.1 - 0.5), (g.0 + 0.5, g.1 + 0.5)],
                PALETTE[3].filled(),
            )))
            .map_err(err(path))?;
        // The rays, the one that sees the goal wide and green.
        for (i, &(angle, range)) in s.rays.iter().enumerate() {
            let sees = s.dg as usize == i + 1;
            let style = if sees { PALETTE[2].stroke_width(4) } else { RED.stroke_width(2) };
            let end = at(angle, range as f64);
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(cx, cy), end], style)))
                .map_err(err(path))?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    end,
                    4,
                    if sees { PALETTE[2].filled() } else { RED.filled() },
                )))
                .map_err(err(path))?;
        }
        // Labels: sonar i and its reading beyond the ray's end; the GR number outside the
        // circle, in the middle of its sector (where the sonar of that sector points).
        let plot = chart.plotting_area().strip_coord_spec();
        let origin = plot.get_base_pixel();
        let px = |p: (f64, f64)| {
            let (x, y) = chart.backend_coord(&p);
            (x - origin.0, y - origin.1)
        };
        for (i, &(angle, range)) in s.rays.iter().enumerate() {
            let label = format!("d{}={:.1}", i + 1, range);
            boxed_text(&plot, &label, px(at(angle, range as f64 + 0.9)), RGBColor(150, 0, 0), path)?;
            // Off the sonar's direction by a quarter of the sector, so that it clears the
            // reading of a ray at full range.
            let gr_at = px(at(angle + std::f64::consts::FRAC_PI_8 / 2.0, sector_r + 1.0));
            boxed_text(&plot, &format!("GR {i}"), gr_at, RGBColor(110, 90, 0), path)?;
        }
        // The robot: a dot with a heading arrow.
        let tip = at(s.heading, 1.3);
        let (tx, ty) = px(tip);
        chart
            .draw_series(std::iter::once(Circle::new((cx, cy), 9, PALETTE[0].filled())))
            .map_err(err(path))?;
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(cx, cy), tip], BLACK.stroke_width(3))))
            .map_err(err(path))?;
        plot.draw(&Circle::new((tx, ty), 3, BLACK.filled())).map_err(err(path))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_float_noise() {
        assert_eq!(tick_label(0.05 + 0.1), "0.15");
        assert_eq!(0.05f64 + 0.1, 0.15000000000000002, "the noise the label drops");
        assert_eq!(tick_label(0.2), "0.2");
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(12.5), "12.5");
    }

    /// Decodes a PNG and checks its size and that it is not one colour.
    pub(crate) fn assert_real_png(path: &Path, min_w: u32, min_h: u32) {
        let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
        assert!(
            img.width() >= min_w && img.height() >= min_h,
            "{}: {}x{}",
            path.display(),
            img.width(),
            img.height()
        );
        let first = *img.get_pixel(0, 0);
        let other = img.pixels().filter(|p| **p != first).count();
        assert!(other > (img.width() * img.height() / 100) as usize, "{}: nearly one colour", path.display());
    }

    #[test]
    fn charts_write_png_files() {
        let dir = tempfile::tempdir().unwrap();
        let cats = vec!["RF".to_string(), "XGB".to_string()];
        let s = vec![Series { name: "accuracy".into(), values: vec![95.0, 94.0] }];
        let p = dir.path().join("bars.png");
        grouped_bars(&p, "t", "%", &cats, &s, Some(100.0)).unwrap();
        assert_real_png(&p, 640, 400);
        let p = dir.path().join("lines.png");
        lines(
            &p,
            "t",
            "round",
            "TR %",
            &[0.0, 1.0, 2.0],
            &[Series { name: "RF".into(), values: vec![50.0, 80.0, 99.0] }],
        )
        .unwrap();
        assert_real_png(&p, 640, 400);
        let p = dir.path().join("hbars.png");
        let panel = BarPanel {
            title: "base".into(),
            categories: cats.clone(),
            series: vec![s[0].clone(), Series { name: "F1".into(), values: vec![90.0, f64::NAN] }],
            paper: vec![Series { name: "accuracy".into(), values: vec![95.4, f64::NAN] }],
        };
        let chart = BarChart {
            title: "t".into(),
            value_desc: "%".into(),
            range: percent_range([95.0, 94.0, 90.0]),
            panels: vec![panel.clone(), panel],
            means: MeanLines::PerSeries,
            digits: 1,
            paper_label: "paper".into(),
        };
        bar_chart(&p, &chart).unwrap();
        assert_real_png(&p, 1000, 300);
        let p = dir.path().join("sheet.png");
        let panel = MapPanel {
            title: "m".into(),
            width: 4,
            height: 4,
            blocked: (0..16).map(|i| i == 1).collect(),
            paths: vec![MapPath {
                cells: vec![(0, 0), (1, 1), (2, 2)],
                colour: PALETTE[1],
                alpha: 0.4,
                width: 8,
            }],
            markers: vec![MapMarker { cell: (2, 2), mark: Mark::Bar(RED), label: "G".into() }],
            note: String::new(),
        };
        let empty = MapPanel { width: 0, height: 0, blocked: vec![], note: "none".into(), ..panel.clone() };
        map_sheet(&p, "sheet", &[panel, empty], 2, &[("expert".into(), Mark::Line(PALETTE[1], 0.4, 8))])
            .unwrap();
        assert_real_png(&p, 800, 400);
        // Only the figures: no temporary file left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
    }

    #[test]
    fn percent_ranges_show_the_differences() {
        assert_eq!(percent_range([91.0, 95.5]), (85.0, 100.0));
        assert_eq!(percent_range([12.0, 95.5]), (0.0, 100.0));
        assert_eq!(percent_range([f64::NAN]), (0.0, 100.0));
        assert_eq!(percent_range([99.9]), (95.0, 100.0));
    }
}
