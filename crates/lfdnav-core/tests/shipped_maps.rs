//! The repository's `maps/` folder is exactly what `write_shipped_maps(SHIPPED_SEED)` writes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use lfdnav_core::{Cell, MapSet, SHIPPED_SEED};

fn shipped_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps")
}

fn files_under(dir: &Path, sub: &str) -> BTreeSet<PathBuf> {
    std::fs::read_dir(dir.join(sub))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join(sub).display()))
        .map(|e| Path::new(sub).join(e.unwrap().file_name()))
        .collect()
}

#[test]
fn regenerating_from_the_documented_seed_reproduces_the_shipped_files() {
    let tmp = tempfile::tempdir().unwrap();
    let written = lfdnav_core::write_shipped_maps(tmp.path(), SHIPPED_SEED).unwrap();
    let shipped = shipped_dir();
    for rel in &written {
        let want =
            std::fs::read(shipped.join(rel)).unwrap_or_else(|e| panic!("shipped {}: {e}", rel.display()));
        let got = std::fs::read(tmp.path().join(rel)).unwrap();
        assert!(
            got == want,
            "{} differs from the shipped file; regenerate (see maps/README.md)",
            rel.display()
        );
    }
    let written: BTreeSet<PathBuf> = written.into_iter().collect();
    let on_disk: BTreeSet<PathBuf> =
        files_under(&shipped, "validation").union(&files_under(&shipped, "train")).cloned().collect();
    assert_eq!(on_disk, written, "maps/ holds exactly the generated files");
}

#[test]
fn shipped_sets_have_the_papers_shape() {
    let val = MapSet::load(shipped_dir().join("validation")).unwrap();
    assert_eq!(val.maps().len(), 40);
    assert_eq!(val.routes().len(), 80);
    for cat in ["easy", "medium", "hard"] {
        for i in 1..=13 {
            let m = val.map(&format!("{cat}_{i:02}.png")).unwrap();
            assert_eq!((m.grid.width(), m.grid.height()), (53, 53));
        }
    }
    assert_eq!(val.map("empty.png").unwrap().grid.blocked_count(), 0);
    let ends: BTreeSet<(Cell, Cell)> = val.iter().map(|(_, r)| (r.start, r.goal)).collect();
    assert_eq!(ends.len(), 2);
    assert!(val.iter().all(|(_, r)| r.heading.is_none()));

    let train = MapSet::load(shipped_dir().join("train")).unwrap();
    assert_eq!((train.maps().len(), train.routes().len()), (60, 1200));
    assert!(train.iter().all(|(_, r)| r.heading.is_some()));
    assert!(train.iter().all(|(_, r)| {
        let (dx, dy) = ((r.goal.x - r.start.x) as f64, (r.goal.y - r.start.y) as f64);
        dx.hypot(dy) >= 20.0
    }));
    let val_grids: BTreeSet<Vec<bool>> = val.maps().iter().map(|m| m.grid.cells().to_vec()).collect();
    assert!(
        train.maps().iter().all(|m| !val_grids.contains(m.grid.cells())),
        "training maps differ from validation maps"
    );
}
