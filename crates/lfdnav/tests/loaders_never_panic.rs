//! Every loader of lfdnav fed random bytes, and random mutations (truncation, byte flips,
//! inserted bytes) of a valid file from the fuzz seed corpus (`fuzz/corpus/`): each returns `Ok`
//! or an `Err` that names the file, never panics. The loaders live in two crates that do not
//! depend on each other; this crate sees both, so one file covers them all. The fuzz targets
//! (`fuzz/README.md`) run the same entry points for minutes; these cases keep the property in the
//! normal suite.

use std::path::Path;

use lfdnav::core::demos::parse_demos_csv;
use lfdnav::core::io::movingai::{parse_map, parse_scen};
use lfdnav::core::io::png::parse_png;
use lfdnav::core::io::ros::{parse_ros_image, parse_ros_yaml, RosMapInfo};
use lfdnav::core::routes_file::parse_routes;
use lfdnav::ml::XgboostClassifier;
use lfdnav::model_file::parse_model;
use proptest::prelude::*;
use proptest::sample::Index;

/// A valid file of each format, the seeds the fuzz targets start from.
mod seed {
    pub const PNG: &[u8] = include_bytes!("../../../fuzz/corpus/png/easy_001.png");
    pub const PGM: &[u8] = include_bytes!("../../../fuzz/corpus/pgm/map_saver_p5.pgm");
    pub const PGM_ASCII: &[u8] = include_bytes!("../../../fuzz/corpus/pgm/ascii_p2.pgm");
    pub const MAP: &[u8] = include_bytes!("../../../fuzz/corpus/movingai_map/maze_12x10.map");
    pub const SCEN: &[u8] = include_bytes!("../../../fuzz/corpus/movingai_scen/arena_5.scen");
    pub const YAML: &[u8] = include_bytes!("../../../fuzz/corpus/ros_yaml/depot.yaml");
    pub const ROUTES: &[u8] = include_bytes!("../../../fuzz/corpus/routes/train_head.csv");
    pub const DEMOS: &[u8] = include_bytes!("../../../fuzz/corpus/demos_csv/three_rows.csv");
    pub const MODEL: &[u8] = include_bytes!("../../../fuzz/corpus/model_json/v1_tree.json");
    pub const XGB: &[u8] = include_bytes!("../../../fuzz/corpus/xgboost_json/v1_binary_base_score.json");
}

/// `seed` cut short, with a few bytes flipped, or with a few random bytes inserted.
fn mutated(seed: &'static [u8]) -> impl Strategy<Value = Vec<u8>> {
    let flips = proptest::collection::vec((any::<Index>(), 1u8..=255), 1..8);
    let insert = (any::<Index>(), proptest::collection::vec(any::<u8>(), 1..16));
    prop_oneof![
        any::<Index>().prop_map(move |at| seed[..at.index(seed.len() + 1)].to_vec()),
        flips.prop_map(move |flips| {
            let mut bytes = seed.to_vec();
            for (at, x) in flips {
                bytes[at.index(seed.len())] ^= x;
            }
            bytes
        }),
        insert.prop_map(move |(at, extra)| {
            let mut bytes = seed.to_vec();
            let at = at.index(seed.len() + 1);
            bytes.splice(at..at, extra);
            bytes
        }),
    ]
}

/// Random bytes (up to 512) or a mutation of `seed`.
fn input(seed: &'static [u8]) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![proptest::collection::vec(any::<u8>(), 0..512), mutated(seed)]
}

/// An error, if any, names the file it came from.
fn names_file<T, E: std::fmt::Display>(result: Result<T, E>, name: &str) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        let msg = e.to_string();
        prop_assert!(msg.contains(name), "the error does not name {}: {}", name, msg);
    }
    Ok(())
}

proptest! {
    #[test]
    fn png_bytes_never_panic(bytes in input(seed::PNG)) {
        names_file(parse_png(&bytes, "p.png"), "p.png")?;
    }

    #[test]
    fn pgm_bytes_never_panic(bytes in prop_oneof![input(seed::PGM), mutated(seed::PGM_ASCII)]) {
        names_file(parse_png(&bytes, "p.pgm"), "p.pgm")?;
        let info = RosMapInfo::new("p.pgm", 0.05, [0.0; 3]);
        names_file(parse_ros_image(&bytes, Path::new("r.pgm"), info), "r.pgm")?;
    }

    #[test]
    fn movingai_map_bytes_never_panic(bytes in input(seed::MAP)) {
        names_file(parse_map(&String::from_utf8_lossy(&bytes), Path::new("p.map")), "p.map")?;
    }

    #[test]
    fn movingai_scen_bytes_never_panic(bytes in input(seed::SCEN)) {
        names_file(parse_scen(&String::from_utf8_lossy(&bytes), Path::new("p.scen")), "p.scen")?;
    }

    #[test]
    fn ros_yaml_bytes_never_panic(bytes in input(seed::YAML)) {
        names_file(parse_ros_yaml(&bytes, "p.yaml"), "p.yaml")?;
    }

    #[test]
    fn routes_csv_bytes_never_panic(bytes in input(seed::ROUTES)) {
        names_file(parse_routes(&bytes, "p.csv"), "p.csv")?;
    }

    #[test]
    fn demos_csv_bytes_never_panic(bytes in input(seed::DEMOS)) {
        names_file(parse_demos_csv(&bytes[..], Path::new("d.csv")), "d.csv")?;
    }

    #[test]
    fn model_json_bytes_never_panic(bytes in input(seed::MODEL)) {
        names_file(parse_model(&String::from_utf8_lossy(&bytes), Path::new("m.json")), "m.json")?;
    }

    #[test]
    fn xgboost_json_bytes_never_panic(bytes in input(seed::XGB)) {
        names_file(XgboostClassifier::from_json_str(&String::from_utf8_lossy(&bytes), Path::new("x.json")), "x.json")?;
    }
}

#[test]
fn seeds_are_valid_files() {
    parse_png(seed::PNG, "p.png").unwrap();
    parse_png(seed::PGM, "p.pgm").unwrap();
    parse_png(seed::PGM_ASCII, "p.pgm").unwrap();
    parse_map(std::str::from_utf8(seed::MAP).unwrap(), Path::new("p.map")).unwrap();
    assert_eq!(parse_scen(std::str::from_utf8(seed::SCEN).unwrap(), Path::new("p.scen")).unwrap().len(), 5);
    parse_ros_yaml(seed::YAML, "p.yaml").unwrap();
    assert_eq!(parse_routes(seed::ROUTES, "p.csv").unwrap().len(), 5);
    assert_eq!(parse_demos_csv(seed::DEMOS, Path::new("d.csv")).unwrap().len(), 3);
    parse_model(std::str::from_utf8(seed::MODEL).unwrap(), Path::new("m.json")).unwrap();
    XgboostClassifier::from_json_str(std::str::from_utf8(seed::XGB).unwrap(), Path::new("x.json")).unwrap();
}
