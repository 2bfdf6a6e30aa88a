//! Figures drawn with `plotters`: grouped bar charts (training metrics, times, TR), line charts
//! (TR against a swept parameter) and a sheet of trajectories on maps.

use std::path::Path;
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use plotters::prelude::*;

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The embedded font is valid TTF; failure would only lose text, never data.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PALETTE: [RGBColor; 8] = [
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
    /// Values, one per category (bar chart) or per x (line chart).
    pub values: Vec<f64>,
}

fn err<E: std::fmt::Debug>(path: &Path) -> impl FnOnce(E) -> anyhow::Error + '_ {
    move |e| anyhow!("cannot draw {}: {e:?}", path.display())
}

/// Renders into a temporary PNG beside `path` and renames it into place.
fn draw_atomic(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}.png",
        path.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            root.fill(&WHITE).map_err(err(path))?;
            draw(&root)?;
            root.present().map_err(err(path))?;
        }
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A grouped bar chart: one group per category, one bar per series.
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
    draw_atomic(path, (width, 520), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(90)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..n_cat as f64, 0f64..top)
            .map_err(err(path))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(y_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(err(path))?;
        let slot = 0.8 / n_ser as f64;
        for (si, s) in series.iter().enumerate() {
            let colour = PALETTE[si % PALETTE.len()];
            chart
                .draw_series(s.values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(ci, &v)| {
                    let x0 = ci as f64 + 0.1 + si as f64 * slot;
                    Rectangle::new([(x0, 0.0), (x0 + slot * 0.92, v)], colour.filled())
                }))
                .map_err(err(path))?
                .label(s.name.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], colour.filled()));
        }
        // Category names, rotated under each group.
        let style = ("sans-serif", 13).into_font().transform(FontTransform::Rotate270).color(&BLACK);
        for (ci, name) in categories.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(ci as f64 + 0.5, 0.0));
            root.draw(&Text::new(name.clone(), (px - 7, py + 84), style.clone())).map_err(err(path))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err(path))?;
        Ok(())
    })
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
    draw_atomic(path, (800, 520), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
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
            .x_label_formatter(&|x| if whole { format!("{x:.0}") } else { format!("{x}") })
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(err(path))?;
        for (si, s) in series.iter().enumerate() {
            let colour = PALETTE[si % PALETTE.len()];
            let pts: Vec<(f64, f64)> =
                xs.iter().copied().zip(s.values.iter().copied()).filter(|(_, y)| y.is_finite()).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(err(path))?
                .label(s.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled()))).map_err(err(path))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err(path))?;
        Ok(())
    })
}

/// One panel of a trajectory sheet: a map (row-major, `true` = blocked) and named paths of cells.
#[derive(Debug, Clone)]
pub struct TrajectoryPanel {
    /// Panel title (map name and route).
    pub title: String,
    /// Map width in cells.
    pub width: usize,
    /// Map height in cells.
    pub height: usize,
    /// Row-major cells, `true` = obstacle.
    pub blocked: Vec<bool>,
    /// Paths as `(label, cells)`; the first point of the first path is the start.
    pub paths: Vec<(String, Vec<(i32, i32)>)>,
    /// The goal cell.
    pub goal: (i32, i32),
}

/// A sheet of trajectory panels, `columns` per row (the paper's Figure 9).
pub fn trajectory_sheet(path: &Path, title: &str, panels: &[TrajectoryPanel], columns: usize) -> Result<()> {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let cell_px = 360u32;
    draw_atomic(path, (cell_px * columns as u32, cell_px * rows as u32 + 40), |root| {
        let (head, body) = root.split_vertically(40);
        head.titled(title, ("sans-serif", 22)).map_err(err(path))?;
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 14))
                .margin(6)
                .build_cartesian_2d(0f64..panel.width as f64, panel.height as f64..0f64)
                .map_err(err(path))?;
            chart
                .draw_series(panel.blocked.iter().enumerate().filter(|(_, &b)| b).map(|(i, _)| {
                    let (x, y) = ((i % panel.width) as f64, (i / panel.width) as f64);
                    Rectangle::new([(x, y), (x + 1.0, y + 1.0)], BLACK.filled())
                }))
                .map_err(err(path))?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(0.0, 0.0), (panel.width as f64, panel.height as f64)],
                    BLACK.stroke_width(1),
                )))
                .map_err(err(path))?;
            for (pi, (label, cells)) in panel.paths.iter().enumerate() {
                let colour = PALETTE[pi % PALETTE.len()];
                let pts: Vec<(f64, f64)> =
                    cells.iter().map(|&(x, y)| (x as f64 + 0.5, y as f64 + 0.5)).collect();
                chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                    .map_err(err(path))?
                    .label(label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                    });
            }
            if let Some((_, cells)) = panel.paths.first() {
                if let Some(&(sx, sy)) = cells.first() {
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            (sx as f64 + 0.5, sy as f64 + 0.5),
                            5,
                            GREEN.filled(),
                        )))
                        .map_err(err(path))?;
                }
            }
            let (gx, gy) = panel.goal;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (gx as f64 + 0.5, gy as f64 + 0.5),
                    5,
                    RED.filled(),
                )))
                .map_err(err(path))?;
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 11))
                .position(SeriesLabelPosition::LowerLeft)
                .draw()
                .map_err(err(path))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn charts_write_png_files() {
        let dir = tempfile::tempdir().unwrap();
        let cats = vec!["RF".to_string(), "XGB".to_string()];
        let s = vec![Series { name: "accuracy".into(), values: vec![95.0, 94.0] }];
        let p = dir.path().join("bars.png");
        grouped_bars(&p, "t", "%", &cats, &s, Some(100.0)).unwrap();
        assert!(std::fs::read(&p).unwrap().starts_with(b"\x89PNG"));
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
        assert!(std::fs::read(&p).unwrap().starts_with(b"\x89PNG"));
        let p = dir.path().join("sheet.png");
        let panel = TrajectoryPanel {
            title: "m".into(),
            width: 4,
            height: 4,
            blocked: vec![
                false, true, false, false, false, false, false, false, false, false, false, false, false,
                false, false, false,
            ],
            paths: vec![("expert".into(), vec![(0, 0), (1, 1), (2, 2)])],
            goal: (2, 2),
        };
        trajectory_sheet(&p, "sheet", &[panel], 2).unwrap();
        assert!(std::fs::read(&p).unwrap().starts_with(b"\x89PNG"));
        // Only the three figures: no temporary file left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }
}
