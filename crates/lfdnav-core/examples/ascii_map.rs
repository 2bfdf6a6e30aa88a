//! Prints a generated map as text (`#` obstacle, `.` free), with the validation route endpoints
//! kept clear: `cargo run -p lfdnav-core --example ascii_map -- hard 3` (category, seed).

use std::io::Write;

use lfdnav_core::generate::{generate, Category, GeneratorConfig};
use lfdnav_core::paper_maps::VALIDATION_ROUTES;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cat: Category = args.first().map_or("hard", |s| s.as_str()).parse()?;
    let seed: u64 = args.get(1).map_or(Ok(0), |s| s.parse())?;
    let ends: Vec<_> = VALIDATION_ROUTES.iter().flat_map(|&(s, g)| [s, g]).collect();
    let g = generate(cat, &GeneratorConfig::default(), &ends, seed)?;
    let mut out = std::io::stdout().lock();
    for row in g.cells().chunks(g.width()) {
        let line: String = row.iter().map(|&b| if b { '#' } else { '.' }).collect();
        if writeln!(out, "{line}").is_err() {
            return Ok(()); // closed pipe
        }
    }
    let _ = writeln!(out, "density {:.3}", g.blocked_count() as f64 / g.cells().len() as f64);
    Ok(())
}
