//! ROS map_server fidelity: hand-made maps whose expected grids are written out here, two real
//! Nav2 maps (`tests/data/ros/`, Apache-2.0, see their SOURCE.md), the write/read round trip and
//! the bad inputs.

use std::path::{Path, PathBuf};

use lfdnav_core::io::load_map_with;
use lfdnav_core::io::ros::{read_ros_cells, write_ros_cells, CellState, UnknownCells};
use lfdnav_core::Cell;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ros").join(name).join(format!("{name}.yaml"))
}

/// `F`ree, `#` occupied, `?` unknown, row by row.
fn states(rows: &[&str]) -> Vec<CellState> {
    rows.iter()
        .flat_map(|r| r.chars())
        .map(|c| match c {
            'F' => CellState::Free,
            '#' => CellState::Occupied,
            '?' => CellState::Unknown,
            other => panic!("bad state {other}"),
        })
        .collect()
}

/// Writes `image` and a YAML naming it with the extra `yaml` lines; reads the map's states.
fn read(dir: &Path, image_name: &str, image: &[u8], yaml: &str) -> lfdnav_core::Result<Vec<CellState>> {
    std::fs::write(dir.join(image_name), image).unwrap();
    let path = dir.join("m.yaml");
    std::fs::write(&path, format!("image: {image_name}\nresolution: 0.05\n{yaml}")).unwrap();
    Ok(read_ros_cells(&path)?.states().collect())
}

/// An ASCII (P2) 8-bit PGM of one row.
fn p2(values: &[u16], maxval: u16) -> Vec<u8> {
    let body: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    format!("P2\n# hand-made\n{} 1\n{maxval}\n{}\n", values.len(), body.join(" ")).into_bytes()
}

// One row of grey values across the thresholds: with negate 0, p = 1 - v/255.
// v:    0     100    127   166   167    204    205    206    254   255
// p:    1.0   0.608  0.502 0.349 0.345  0.200  0.196  0.192  0.004 0.0
const GREYS: [u16; 10] = [0, 100, 127, 166, 167, 204, 205, 206, 254, 255];

#[test]
fn trinary_default_thresholds() {
    let dir = tempfile::tempdir().unwrap();
    let got = read(dir.path(), "t.pgm", &p2(&GREYS, 255), "").unwrap();
    // occupied p >= 0.65, free p <= 0.196 (0.196 read as f32 as map_server does; 205 gives
    // p = 0.19607843 > 0.196: unknown, which is why map_saver writes unknown as 205).
    assert_eq!(got, states(&["#??????FFF"]));
}

#[test]
fn trinary_custom_thresholds_and_negate() {
    let dir = tempfile::tempdir().unwrap();
    let got =
        read(dir.path(), "t.pgm", &p2(&GREYS, 255), "occupied_thresh: 0.5\nfree_thresh: 0.35\n").unwrap();
    assert_eq!(got, states(&["###FFFFFFF"]), "127: p 0.502 >= 0.5; 166: p 0.349 <= 0.35");
    // negate 1: p = v / 255, so white is occupied.
    let got = read(dir.path(), "t.pgm", &p2(&GREYS, 255), "negate: 1\n").unwrap();
    assert_eq!(got, states(&["F??#######"]), "v 166: p 0.651 >= 0.65; 100: p 0.392 unknown; 0 free");
}

#[test]
fn scale_counts_graded_cells_as_occupied_and_alpha_as_unknown() {
    let dir = tempfile::tempdir().unwrap();
    let got = read(dir.path(), "s.pgm", &p2(&GREYS, 255), "mode: scale\n").unwrap();
    assert_eq!(got, states(&["#######FFF"]));
    // RGBA PNG: grey 0 opaque, grey 255 opaque, grey 255 half transparent, grey 0 transparent.
    let px = vec![0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 128, 0, 0, 0, 0];
    let img = image::RgbaImage::from_raw(4, 1, px).unwrap();
    img.save(dir.path().join("a.png")).unwrap();
    let bytes = std::fs::read(dir.path().join("a.png")).unwrap();
    assert_eq!(read(dir.path(), "a.png", &bytes, "mode: scale\n").unwrap(), states(&["#F??"]));
    assert_eq!(read(dir.path(), "a.png", &bytes, "mode: trinary\n").unwrap(), states(&["#F??"]));
}

#[test]
fn raw_values_are_ros_cell_values() {
    let dir = tempfile::tempdir().unwrap();
    // 0 free, 19 = 19 % <= 0.196 free, 20 % graded -> occupied, 100 occupied, 101..255 unknown.
    let got = read(dir.path(), "r.pgm", &p2(&[0, 19, 20, 100, 101, 255], 255), "mode: raw\n").unwrap();
    assert_eq!(got, states(&["FF##??"]));
    let negated = read(dir.path(), "r.pgm", &p2(&[0, 19, 20, 100, 101, 255], 255), "mode: raw\nnegate: 1\n");
    assert_eq!(negated.unwrap(), states(&["FF##??"]), "map_server does not negate raw values");
}

#[test]
fn binary_and_sixteen_bit_pgm() {
    let dir = tempfile::tempdir().unwrap();
    // P5, 8 bit, two rows.
    let mut p5 = b"P5\n3 2\n255\n".to_vec();
    p5.extend_from_slice(&[0, 205, 254, 254, 254, 0]);
    assert_eq!(read(dir.path(), "b.pgm", &p5, "").unwrap(), states(&["#?F", "FF#"]));
    // P5, 16 bit big-endian: 205 × 257 is the 16-bit 205.
    let mut p5_16 = b"P5\n3 1\n65535\n".to_vec();
    for v in [0u16, 205 * 257, 65535] {
        p5_16.extend_from_slice(&v.to_be_bytes());
    }
    assert_eq!(read(dir.path(), "w.pgm", &p5_16, "").unwrap(), states(&["#?F"]));
    // P2, 16 bit.
    assert_eq!(read(dir.path(), "w2.pgm", &p2(&[65535, 0, 205 * 257], 65535), "").unwrap(), states(&["F#?"]));
}

#[test]
fn real_turtlebot3_map() {
    let path = data("tb3_sandbox");
    let cells = read_ros_cells(&path).unwrap();
    // Pixel histogram of tb3_sandbox.pgm: 870 × 0, 138683 × 205, 7903 × 254.
    assert_eq!((cells.occupied.width(), cells.occupied.height()), (384, 384));
    assert_eq!((cells.occupied.blocked_count(), cells.unknown.blocked_count()), (870, 138683));
    let free = load_map_with(&path, UnknownCells::Free).unwrap();
    assert_eq!(free.grid.blocked_count(), 870);
    let blocked = load_map_with(&path, UnknownCells::Blocked).unwrap();
    assert_eq!((blocked.grid.blocked_count(), blocked.unknown_cells), (870 + 138683, 138683));
    let frame = blocked.frame.unwrap();
    assert_eq!((frame.resolution(), frame.origin()), (0.05, [-10.0, -10.0]));
    // The bottom-left cell (our last row) is centred 2.5 cm from the origin; the map frame's
    // (0, 0) m is the centre of the 384 × 0.05 m square: cell (200, 183).
    let (x, y) = frame.to_metres(Cell::new(0, 383));
    assert!((x + 9.975).abs() < 1e-12 && (y + 9.975).abs() < 1e-12, "{x} {y}");
    assert_eq!(frame.to_cell(0.0, 0.0), Some(Cell::new(200, 183)));
}

#[test]
fn real_depot_map_reads_205_as_free_under_its_free_thresh() {
    // depot.yaml sets free_thresh 0.25: the 8894 pixels of grey 205 (p = 0.196) are free.
    let cells = read_ros_cells(data("depot")).unwrap();
    assert_eq!((cells.occupied.width(), cells.occupied.height()), (604, 307));
    assert_eq!((cells.occupied.blocked_count(), cells.unknown.blocked_count()), (5947, 0));
}

#[test]
fn written_maps_read_back_to_the_same_cells() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["tb3_sandbox", "depot"] {
        let mut cells = read_ros_cells(data(name)).unwrap();
        for image in ["copy.pgm", "copy.png"] {
            cells.info.image = PathBuf::from(image);
            let yaml = dir.path().join("copy.yaml");
            write_ros_cells(&yaml, &cells).unwrap();
            assert_eq!(read_ros_cells(&yaml).unwrap(), cells, "{name} as {image}");
        }
    }
    // A PGM as map_saver writes it: P5, 8 bit, unknown 205.
    let bytes = std::fs::read(dir.path().join("copy.pgm")).unwrap();
    assert!(bytes.starts_with(b"P5\n604 307\n255\n"));
}

fn err(dir: &Path, yaml: &str) -> String {
    let path = dir.join("bad.yaml");
    std::fs::write(&path, yaml).unwrap();
    load_map_with(&path, UnknownCells::Blocked).unwrap_err().to_string()
}

#[test]
fn bad_inputs_name_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("ok.pgm"), p2(&[0, 255], 255)).unwrap();
    let bad = d.join("bad.yaml").display().to_string();
    let e = err(d, "image: gone.pgm\nresolution: 0.05\n");
    assert!(e.starts_with(&format!("{bad}:1: cannot read image file")) && e.contains("gone.pgm"), "{e}");
    std::fs::write(d.join("junk.pgm"), b"P5\nnot a pgm").unwrap();
    let e = err(d, "image: junk.pgm\nresolution: 0.05\n");
    assert!(e.contains("junk.pgm") && e.contains("cannot decode image"), "{e}");
    assert_eq!(
        err(d, "image: ok.pgm\nresolution: 0\n"),
        format!("{bad}:2: `resolution` must be positive, got 0")
    );
    assert_eq!(
        err(d, "image: ok.pgm\nresolution: -0.05\n"),
        format!("{bad}:2: `resolution` must be positive, got -0.05")
    );
    assert_eq!(
        err(d, "image: ok.pgm\nresolution: 0.05\noccupied_thresh: 1.2\n"),
        format!("{bad}:3: `occupied_thresh` must be in [0, 1], got 1.2")
    );
    assert!(err(d, "image: ok.pgm\nresolution: 0.05\nfree_thresh: 0.7\n")
        .starts_with(&format!("{bad}:3: `free_thresh` (0.7) must be below `occupied_thresh` (0.65)")));
    assert_eq!(
        err(d, "image: ok.pgm\nresolution: 0.05\norigin: [0, 0, 0.3]\n"),
        format!("{bad}:3: origin yaw 0.3 is not supported: lfdnav needs an unrotated map frame (yaw 0)")
    );
}

#[test]
fn image_paths_resolve_as_map_server_does() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("maps/office")).unwrap();
    std::fs::create_dir_all(d.join("shared")).unwrap();
    std::fs::write(d.join("shared/floor.pgm"), p2(&[0, 255], 255)).unwrap();
    // Relative: against the YAML's folder, even when it leaves it.
    let rel = d.join("maps/office/rel.yaml");
    std::fs::write(&rel, "image: ../../shared/floor.pgm\nresolution: 0.1\n").unwrap();
    assert_eq!(read_ros_cells(&rel).unwrap().occupied.cells(), &[true, false]);
    // Absolute: as written.
    let abs = d.join("maps/office/abs.yaml");
    std::fs::write(&abs, format!("image: {}\nresolution: 0.1\n", d.join("shared/floor.pgm").display()))
        .unwrap();
    assert_eq!(read_ros_cells(&abs).unwrap().occupied.cells(), &[true, false]);
    // The YAML's folder, not the working directory: a bare name next to the YAML is not found.
    let bare = d.join("maps/office/bare.yaml");
    std::fs::write(&bare, "image: floor.pgm\nresolution: 0.1\n").unwrap();
    assert!(read_ros_cells(&bare).unwrap_err().to_string().contains("maps/office/floor.pgm"));
}
