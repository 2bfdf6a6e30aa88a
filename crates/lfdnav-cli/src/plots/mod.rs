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

mod bars;
mod lines;
mod maps;
mod sensing;
#[cfg(test)]
mod tests;

pub use bars::*;
pub use lines::*;
pub use maps::*;
pub use sensing::*;

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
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
