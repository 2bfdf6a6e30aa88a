//! `lfdnav maps generate` and `lfdnav maps show`.

use std::process::ExitCode;

use anyhow::{Context, Result};
use lfdnav::core::render::{write_render_png, RenderOptions};
use lfdnav::core::robotmap::RobotMap;
use lfdnav::core::routes_file::{read_routes, read_routes_numbered};

use crate::args::MapsCommand;
use crate::config::map_options;
use crate::output::{outln, print_json};

/// Runs a `maps` subcommand.
pub fn run(cmd: MapsCommand) -> Result<ExitCode> {
    match cmd {
        MapsCommand::Generate { out, seed, size, train_maps, train_routes, json } => {
            anyhow::ensure!(train_maps >= 1, "--train-maps must be at least 1");
            anyhow::ensure!(train_routes >= 1, "--train-routes must be at least 1");
            let sized = lfdnav::core::paper_maps::ShippedConfig::sized(size)
                .with_context(|| format!("--size {size}"))?;
            let config = lfdnav::core::paper_maps::ShippedConfig {
                train_maps_per_category: train_maps,
                routes_per_train_map: train_routes,
                ..sized
            };
            let files = lfdnav::core::paper_maps::write_shipped_maps_with(&out, seed, &config)
                .with_context(|| format!("cannot generate maps into {}", out.display()))?;
            if json {
                let count = |folder: &str, ext: &str| {
                    files
                        .iter()
                        .filter(|f| f.starts_with(folder) && f.extension().is_some_and(|e| e == ext))
                        .count()
                };
                let routes = |folder: &str| -> Result<usize> {
                    let path = out.join(folder).join(lfdnav::core::mapset::ROUTES_FILE);
                    Ok(read_routes(&path)?.len())
                };
                print_json(&serde_json::json!({
                    "out": out,
                    "seed": seed,
                    "size": size,
                    "files": files,
                    "validation": {"maps": count("validation", "png"), "routes": routes("validation")?},
                    "train": {"maps": count("train", "png"), "routes": routes("train")?},
                }))?;
            } else {
                outln!("wrote {} files under {}", files.len(), out.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        MapsCommand::Resample { map, cell_size, out, routes, routes_out, json } => {
            let size: lfdnav::core::Length =
                cell_size.parse().map_err(|e| anyhow::anyhow!("--cell-size {cell_size}: {e}"))?;
            crate::guard::check_file_out("--out", &out)?;
            crate::guard::refuse_overwriting_inputs("--out", &out, &[("--map", &map)])?;
            if let Some(ro) = &routes_out {
                crate::guard::check_file_out("--routes-out", ro)?;
                let mut inputs = vec![("--map", map.as_path())];
                inputs.extend(routes.as_deref().map(|r| ("--routes", r)));
                crate::guard::refuse_overwriting_inputs("--routes-out", ro, &inputs)?;
            }
            let r = lfdnav::core::resample::resample_map_file(&map, size, &out)?;
            let coarse_name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let mut n_routes = None;
            if let (Some(routes), Some(routes_out)) = (&routes, &routes_out) {
                let fine = RobotMap::load(&map, &Default::default())?;
                let fine_name = map.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let records = lfdnav::core::resample::resample_routes(
                    routes,
                    &fine_name,
                    fine.frame.as_ref(),
                    r.fine_size.1,
                    r.factor,
                    &coarse_name,
                )?;
                lfdnav::core::routes_file::write_routes(routes_out, &records)?;
                n_routes = Some(records.len());
            }
            let c = &r.coarse;
            let (w, h) = (c.occupied.width(), c.occupied.height());
            if json {
                print_json(&serde_json::json!({
                    "map": map, "out": out, "factor": r.factor, "resolution": c.info.resolution,
                    "origin": c.info.origin, "fine": [r.fine_size.0, r.fine_size.1], "width": w, "height": h,
                    "occupied": c.occupied.blocked_count(), "unknown": c.unknown.blocked_count(),
                    "routes": n_routes, "routes_out": routes_out,
                }))?;
            } else {
                let routes = n_routes
                    .zip(routes_out.as_ref())
                    .map(|(n, p)| format!("; {n} route(s) -> {}", p.display()))
                    .unwrap_or_default();
                outln!(
                    "{}: {}x{} cells at {} m -> {}: {w}x{h} cells at {} m ({} fine cells a side), {} occupied, {} unknown{routes}",
                    map.display(),
                    r.fine_size.0,
                    r.fine_size.1,
                    c.info.resolution / r.factor as f64,
                    out.display(),
                    c.info.resolution,
                    r.factor,
                    c.occupied.blocked_count(),
                    c.unknown.blocked_count(),
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        MapsCommand::Show { map, routes, out, scale, robot, seed: _, json } => {
            let options = map_options(&robot);
            let loaded = RobotMap::load(&map, &options)?;
            let grid = &loaded.map;
            let out = out.unwrap_or_else(|| map.with_extension("render.png"));
            crate::guard::check_file_out("--out", &out)?;
            let mut inputs = vec![("--map", map.as_path())];
            inputs.extend(routes.as_deref().map(|r| ("--routes", r)));
            crate::guard::refuse_overwriting_inputs("--out", &out, &inputs)?;
            let name = map.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let mut trajectories = Vec::new();
            let mut endpoints = Vec::new();
            let mut drawn = Vec::new();
            if let Some(r) = &routes {
                for mut row in read_routes_numbered(r)?.into_iter().filter(|row| {
                    row.record.map == name
                        || std::path::Path::new(&row.record.map).file_name() == map.file_name()
                }) {
                    row.resolve(loaded.frame.as_ref(), r)?;
                    let route = row.record.route;
                    endpoints.push((route.start, route.goal));
                    let path = lfdnav::core::astar(&loaded.space, route.start, route.goal);
                    drawn.push(serde_json::json!({
                        "sx": route.start.x, "sy": route.start.y,
                        "gx": route.goal.x, "gy": route.goal.y,
                        "optimal_length": path.as_ref().map(|p| p.length),
                        "optimal_length_m": loaded.frame.zip(path.as_ref()).map(|(f, p)| f.metres(p.length)),
                    }));
                    if let Some(p) = path {
                        trajectories.push(lfdnav::core::render::Trajectory::new(
                            p.cells,
                            lfdnav::core::render::EXPERT_COLOUR,
                            "",
                        ));
                    }
                }
            }
            let opts = RenderOptions {
                scale: scale as usize,
                inflated: (loaded.robot_radius >= 1.0).then(|| loaded.space.clone()),
                ..RenderOptions::default()
            };
            let (start, goal) = endpoints.first().map(|&(s, g)| (Some(s), Some(g))).unwrap_or((None, None));
            write_render_png(&out, grid, &trajectories, start, goal, &opts)?;
            if json {
                print_json(&serde_json::json!({
                    "map": map,
                    "width": grid.width(),
                    "height": grid.height(),
                    "blocked": grid.blocked_count(),
                    "unknown_cells": loaded.unknown_cells,
                    "unknown": options.unknown.name(),
                    "robot_radius": loaded.robot_radius,
                    "free_for_robot": loaded.space.cells().len() - loaded.space.blocked_count(),
                    "frame": loaded.frame,
                    "routes": drawn,
                    "out": out,
                }))?;
                return Ok(ExitCode::SUCCESS);
            }
            let frame = loaded
                .frame
                .map(|f| {
                    let [ox, oy] = f.origin();
                    format!(", {} m/cell, origin ({ox}, {oy}) m", f.resolution())
                })
                .unwrap_or_default();
            let unknown = if loaded.unknown_cells > 0 {
                format!(", {} unknown ({})", loaded.unknown_cells, options.unknown.name())
            } else {
                String::new()
            };
            let robot = if loaded.robot_radius > 0.0 {
                format!(
                    "; robot radius {} cells: {} cells free for its centre",
                    loaded.robot_radius,
                    loaded.space.cells().len() - loaded.space.blocked_count()
                )
            } else {
                String::new()
            };
            outln!(
                "{}: {}x{} cells{frame}, {} blocked{unknown}{robot}; {} route(s) drawn -> {}",
                map.display(),
                grid.width(),
                grid.height(),
                grid.blocked_count(),
                endpoints.len(),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
