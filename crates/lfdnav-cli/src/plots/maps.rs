//! Sheets of maps with paths and markers.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::*;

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
pub(super) fn titled_box<'a>(area: &Area<'a>, title: &str, aspect: f64, path: &Path) -> Result<Area<'a>> {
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

pub(super) fn draw_cells(
    chart: &mut MapChart<'_, '_>,
    width: usize,
    height: usize,
    blocked: &[bool],
    path: &Path,
) -> Result<()> {
    chart
        .draw_series(blocked.iter().enumerate().filter(|&(_, &b)| b).map(|(i, _)| {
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
pub(super) fn boxed_text(
    area: &Area<'_>,
    text: &str,
    at: (i32, i32),
    colour: RGBColor,
    path: &Path,
) -> Result<()> {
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

/// The goal's cell, filled, around `g` (the cell's centre in map coordinates).
pub(super) fn draw_goal_cell(chart: &mut MapChart<'_, '_>, g: (f64, f64), path: &Path) -> Result<()> {
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(g.0 - 0.5, g.1 - 0.5), (g.0 + 0.5, g.1 + 0.5)],
            PALETTE[3].filled(),
        )))
        .map_err(err(path))?;
    Ok(())
}
