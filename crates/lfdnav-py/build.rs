//! Embeds the shipped map sets (`maps/validation`, `maps/train` at the workspace root) in the
//! extension module: writes `$OUT_DIR/shipped_maps.rs` with one `include_bytes!` per file, so the
//! wheel needs no files at hand.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let maps = manifest.join("../../maps");
    let mut out = String::new();
    for set in ["validation", "train"] {
        let dir = maps.join(set);
        println!("cargo:rerun-if-changed={}", dir.display());
        let files = list(&dir);
        let ident = set.to_ascii_uppercase();
        writeln!(out, "/// The `{set}` map set: (file name, bytes), `routes.csv` included.").unwrap();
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

/// The PNG files and `routes.csv` of `dir`, sorted by name.
fn list(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| {
        panic!("cannot list the shipped maps in {}: {e} (build from a full checkout)", dir.display())
    });
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            name == "routes.csv" || name.ends_with(".png")
        })
        .collect();
    files.sort();
    assert!(files.iter().any(|p| p.ends_with("routes.csv")), "{} has no routes.csv", dir.display());
    files
}
