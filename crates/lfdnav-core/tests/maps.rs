//! Integration tests of the map layer: the shipped `maps/` folder is exactly what
//! `write_shipped_maps(SHIPPED_SEED)` writes, and bad input files give errors that name the place.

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
    assert_eq!((train.maps().len(), train.routes().len()), (600, 12000));
    assert!(train.map("easy_001.png").is_some() && train.map("hard_200.png").is_some());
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

/// The message of `MapSet::load(dir)`'s error.
fn load_error(dir: &Path) -> String {
    MapSet::load(dir).unwrap_err().to_string()
}

fn open_grid(w: usize, h: usize) -> lfdnav_core::OccupancyGrid {
    lfdnav_core::OccupancyGrid::new(w, h)
}

#[test]
fn truncated_png_in_a_map_set_names_the_png() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = lfdnav_core::io::png::encode_png(&open_grid(20, 20)).unwrap();
    std::fs::write(dir.path().join("cut.png"), &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(dir.path().join("routes.csv"), "map,sx,sy,gx,gy\ncut.png,0,0,5,5\n").unwrap();
    let msg = load_error(dir.path());
    assert!(
        msg.starts_with(&format!("{}:0: cannot decode image", dir.path().join("cut.png").display())),
        "{msg}"
    );
}

#[test]
fn ros_maps_load_through_the_map_set_and_bad_yaml_names_the_line() {
    let dir = tempfile::tempdir().unwrap();
    // A binary PGM (what map_server usually ships): 4x2, a black pixel at (3, 0), unknown 205 at (0, 1).
    let mut pgm = b"P5\n4 2\n255\n".to_vec();
    pgm.extend_from_slice(&[254, 254, 254, 0, 205, 254, 254, 254]);
    std::fs::write(dir.path().join("lab.pgm"), &pgm).unwrap();
    let yaml = dir.path().join("lab.yaml");
    std::fs::write(&yaml, "image: lab.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
    std::fs::write(dir.path().join("routes.csv"), "map,sx,sy,gx,gy,heading\nlab.yaml,0,0,2,1,3\n").unwrap();
    let set = MapSet::load(dir.path()).unwrap();
    let g = &set.maps()[0].grid;
    assert_eq!(g.cells(), &[false, false, false, true, true, false, false, false]);

    std::fs::write(&yaml, "resolution: 0.05\norigin: [0.0, 0.0, 0.0]\n").unwrap();
    assert_eq!(load_error(dir.path()), format!("{}:2: missing key `image`", yaml.display()));
    std::fs::write(&yaml, "image: lab.pgm\nresolution: 0.05\noccupied_thresh: 1.2\n").unwrap();
    assert_eq!(
        load_error(dir.path()),
        format!("{}:3: `occupied_thresh` must be in [0, 1], got 1.2", yaml.display())
    );
    std::fs::write(&yaml, "image: lab.pgm\nresolution: 0.05\nfree_thresh: 0.9\n").unwrap();
    assert!(load_error(dir.path())
        .starts_with(&format!("{}:3: `free_thresh` (0.9) must be below", yaml.display())));
}

#[test]
fn bad_routes_name_the_routes_file_line_and_cell() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = open_grid(12, 12);
    g.fill_rect(6, 0, 6, 11, true); // a wall from top to bottom
    lfdnav_core::io::png::write_png(dir.path().join("wall.png"), &g).unwrap();
    let routes = dir.path().join("routes.csv");
    let cases = [
        ("wall.png,1,1,3,3,\nwall.png,6,4,3,3,\n", ":3: start (6, 4) is an obstacle on map wall.png"),
        ("wall.png,1,1,10,10,\n", ":2: goal (10, 10) cannot be reached from start (1, 1) on map wall.png"),
        ("wall.png,1,1,3,3,12\n", ":2: heading 12 is not in 0..7"),
        ("wall.png,1,1,3,x,\n", ":2: `gy` must be an integer, got \"x\""),
        ("wall.png,1,1,12,3,\n", ":2: goal (12, 3) is outside the 12x12 map on map wall.png"),
    ];
    for (rows, want) in cases {
        std::fs::write(&routes, format!("map,sx,sy,gx,gy,heading\n{rows}")).unwrap();
        assert_eq!(load_error(dir.path()), format!("{}{want}", routes.display()));
    }
    std::fs::write(&routes, "map,sx,sy,gx\nwall.png,1,1,3\n").unwrap();
    assert_eq!(load_error(dir.path()), format!("{}:1: missing column `gy` in the header", routes.display()));
}
