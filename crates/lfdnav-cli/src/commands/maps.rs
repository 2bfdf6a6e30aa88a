//! `lfdnav maps generate` and `lfdnav maps show`.

use std::process::ExitCode;

use anyhow::{Context, Result};
use lfdnav_core::render::{write_render_png, RenderOptions};
use lfdnav_core::routes::read_routes;

use crate::args::MapsCommand;
use crate::output::{outln, print_json};

/// Runs a `maps` subcommand.
pub fn run(cmd: MapsCommand) -> Result<ExitCode> {
    match cmd {
        MapsCommand::Generate { out, seed, train_maps, train_routes, json } => {
            anyhow::ensure!(train_maps >= 1, "--train-maps must be at least 1");
            anyhow::ensure!(train_routes >= 1, "--train-routes must be at least 1");
            let config = lfdnav_core::shipped::ShippedConfig {
                train_maps_per_category: train_maps,
                routes_per_train_map: train_routes,
                ..Default::default()
            };
            let files = lfdnav_core::shipped::write_shipped_maps_with(&out, seed, &config)
                .with_context(|| format!("cannot generate maps into {}", out.display()))?;
            if json {
                let count = |folder: &str, ext: &str| {
                    files
                        .iter()
                        .filter(|f| f.starts_with(folder) && f.extension().is_some_and(|e| e == ext))
                        .count()
                };
                let routes = |folder: &str| -> Result<usize> {
                    let path = out.join(folder).join(lfdnav_core::mapset::ROUTES_FILE);
                    Ok(read_routes(&path)?.len())
                };
                print_json(&serde_json::json!({
                    "out": out,
                    "seed": seed,
                    "files": files,
                    "validation": {"maps": count("validation", "png"), "routes": routes("validation")?},
                    "train": {"maps": count("train", "png"), "routes": routes("train")?},
                }))?;
            } else {
                outln!("wrote {} files under {}", files.len(), out.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        MapsCommand::Show { map, routes, out, scale, seed: _, json } => {
            let grid = lfdnav_core::io::load_map(&map)?;
            let out = out.unwrap_or_else(|| map.with_extension("render.png"));
            let name = map.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let mut trajectories = Vec::new();
            let mut endpoints = Vec::new();
            let mut drawn = Vec::new();
            if let Some(r) = &routes {
                for rec in read_routes(r)?.into_iter().filter(|rec| {
                    rec.map == name || std::path::Path::new(&rec.map).file_name() == map.file_name()
                }) {
                    endpoints.push((rec.route.start, rec.route.goal));
                    let path = lfdnav_core::astar(&grid, rec.route.start, rec.route.goal);
                    drawn.push(serde_json::json!({
                        "sx": rec.route.start.x, "sy": rec.route.start.y,
                        "gx": rec.route.goal.x, "gy": rec.route.goal.y,
                        "optimal_length": path.as_ref().map(|p| p.length),
                    }));
                    if let Some(p) = path {
                        trajectories.push(lfdnav_core::render::Trajectory::new(
                            p.cells,
                            lfdnav_core::render::EXPERT_COLOUR,
                            "",
                        ));
                    }
                }
            }
            let opts = RenderOptions { scale: scale as usize, ..RenderOptions::default() };
            let (start, goal) = endpoints.first().map(|&(s, g)| (Some(s), Some(g))).unwrap_or((None, None));
            write_render_png(&out, &grid, &trajectories, start, goal, &opts)?;
            if json {
                print_json(&serde_json::json!({
                    "map": map,
                    "width": grid.width(),
                    "height": grid.height(),
                    "blocked": grid.blocked_count(),
                    "routes": drawn,
                    "out": out,
                }))?;
                return Ok(ExitCode::SUCCESS);
            }
            outln!(
                "{}: {}x{} cells, {} blocked; {} route(s) drawn -> {}",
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
