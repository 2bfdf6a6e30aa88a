//! Writes the shipped map sets: `cargo run -p lfdnav-core --example generate_maps -- maps [seed]`.
//!
//! With no arguments it writes `maps/` at the repository root with the documented seed
//! ([`lfdnav_core::SHIPPED_SEED`]), then checks that the validation set loads with 40 maps and 80
//! routes.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .first()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps"));
    let seed = match args.get(1) {
        Some(s) => s.parse()?,
        None => lfdnav_core::SHIPPED_SEED,
    };
    let files = lfdnav_core::write_shipped_maps(&out, seed)?;
    let val = lfdnav_core::MapSet::load(out.join("validation"))?;
    assert_eq!((val.maps().len(), val.routes().len()), (40, 80));
    let train = lfdnav_core::MapSet::load(out.join("train"))?;
    println!(
        "wrote {} files to {} (seed {seed}): validation {} maps / {} routes, train {} maps / {} routes",
        files.len(),
        out.display(),
        val.maps().len(),
        val.routes().len(),
        train.maps().len(),
        train.routes().len()
    );
    Ok(())
}
