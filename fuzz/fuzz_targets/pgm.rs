//! Any bytes as a PGM map: the image reader behind `.pgm` maps (`parse_png`, which guesses PNM
//! from the content) and the map_server image reader (`parse_ros_image`, unknown cells kept)
//! return a result or an error, never panic. An accepted grid survives a write as an 8-bit PGM
//! (`encode_pgm`) → read round trip; the ROS cells have the image's size and no cell is both
//! occupied and unknown.
#![no_main]
use std::path::Path;

use lfdnav_core::io::png::parse_png;
use lfdnav_core::io::ros::{encode_pgm, parse_ros_image, RosMapInfo};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let grid = parse_png(data, "fuzz.pgm");
    if let Ok(grid) = &grid {
        let pixels: Vec<u8> = grid.cells().iter().map(|&b| if b { 0 } else { 255 }).collect();
        let bytes = encode_pgm(&pixels, grid.width(), grid.height());
        assert_eq!(&parse_png(&bytes, "again.pgm").expect("our own PGM decodes"), grid);
    }
    let info = RosMapInfo::new("fuzz.pgm", 0.05, [0.0; 3]);
    let cells = parse_ros_image(data, Path::new("fuzz.pgm"), info);
    assert_eq!(cells.is_ok(), grid.is_ok(), "both readers decode the same images");
    if let (Ok(cells), Ok(grid)) = (cells, grid) {
        assert_eq!((cells.occupied.width(), cells.occupied.height()), (grid.width(), grid.height()));
        assert_eq!((cells.unknown.width(), cells.unknown.height()), (grid.width(), grid.height()));
        assert!(cells.occupied.cells().iter().zip(cells.unknown.cells()).all(|(&o, &u)| !(o && u)));
    }
});
