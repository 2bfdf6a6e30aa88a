//! `lfdnav maps generate` and `lfdnav maps show`.

use std::process::ExitCode;

use anyhow::{Context, Result};
use lfdnav_core::render::{write_render_png, RenderOptions};
use lfdnav_core::routes::read_routes;

use crate::args::MapsCommand;

/// Runs a `maps` subcommand.
pub fn run(cmd: MapsCommand) -> Result<ExitCode> {
    match cmd {
        MapsCommand::Generate { out, seed } => {
            let files = lfdnav_core::write_shipped_maps(&out, seed)
                .with_context(|| format!("cannot generate maps into {}", out.display()))?;
            println!("wrote {} files under {}", files.len(), out.display());
            Ok(ExitCode::SUCCESS)
        }
        MapsCommand::Show { map, routes, out, scale, seed: _ } => {
            let grid = lfdnav_core::io::load_map(&map)?;
            let out = out.unwrap_or_else(|| map.with_extension("render.png"));
            let name = map.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let mut trajectories = Vec::new();
            let mut endpoints = Vec::new();
            if let Some(r) = &routes {
                for rec in read_routes(r)?.into_iter().filter(|rec| {
                    rec.map == name || std::path::Path::new(&rec.map).file_name() == map.file_name()
                }) {
                    endpoints.push((rec.route.start, rec.route.goal));
                    if let Some(p) = lfdnav_core::astar(&grid, rec.route.start, rec.route.goal) {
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
            println!(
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
