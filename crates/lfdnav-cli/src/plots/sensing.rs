//! The picture of what the robot senses from one pose.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::*;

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
            draw_goal_cell(&mut chart, g, path)?;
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
        draw_goal_cell(&mut chart, g, path)?;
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
