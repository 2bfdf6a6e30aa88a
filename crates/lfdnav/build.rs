//! Embeds the shipped map sets (`maps/validation`, `maps/train` at the workspace root) and the
//! MovingAI benchmark maps of the core crate's tests (`unseen`'s default family) in the crate:
//! writes `$OUT_DIR/shipped_maps.rs` with one `include_bytes!` per file, so an installed command
//! or wheel needs no files at hand.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let maps = manifest.join("../../maps");
    let mut out = String::new();
    let movingai = manifest.join("../lfdnav-core/tests/data/movingai");
    for (set, dir) in
        [("validation", maps.join("validation")), ("train", maps.join("train")), ("movingai", movingai)]
    {
        println!("cargo:rerun-if-changed={}", dir.display());
        let files = list(&dir);
        let ident = set.to_ascii_uppercase();
        writeln!(out, "/// The `{set}` files: (file name, bytes).").unwrap();
        writeln!(out, "pub static {ident}: &[(&str, &[u8])] = &[").unwrap();
        for f in files {
            let name = f.file_name().unwrap().to_string_lossy().into_owned();
            let abs = f.canonicalize().expect("canonical path");
            writeln!(out, "    ({name:?}, include_bytes!({:?})),", abs.display().to_string()).unwrap();
        }
        writeln!(out, "];").unwrap();
    }
    let dest = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR")).join("shipped_maps.rs");
    std::fs::write(dest, out).expect("write shipped_maps.rs");
}

/// The map files (PNG, MovingAI `.map`), scenario files and `routes.csv` of `dir`, sorted by name.
fn list(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| {
        panic!("cannot list the shipped maps in {}: {e} (build from a full checkout)", dir.display())
    });
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            name == "routes.csv" || [".png", ".map", ".scen"].iter().any(|e| name.ends_with(e))
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} has no map files", dir.display());
    files
}
