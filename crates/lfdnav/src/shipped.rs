//! The map sets shipped with lfdnav (`maps/train`, `maps/validation` at the workspace root),
//! compiled into the crate by `build.rs`, so an installed command or wheel needs no files.

use crate::error::Result;
use lfdnav_core::routes_file::parse_routes;
use lfdnav_core::MapSet;

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/shipped_maps.rs"));
}

/// One of the two shipped map sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShippedSet {
    /// The paper's 40 validation maps (13 easy, 13 medium, 13 hard, 1 empty), 2 routes each.
    Validation,
    /// The 600 generated training maps, 20 routes each.
    Train,
}

impl ShippedSet {
    /// The folder name under `maps/`: `train` or `validation`.
    pub fn name(self) -> &'static str {
        match self {
            ShippedSet::Validation => "validation",
            ShippedSet::Train => "train",
        }
    }

    /// The embedded files: (file name, bytes), `routes.csv` included.
    pub fn files(self) -> &'static [(&'static str, &'static [u8])] {
        match self {
            ShippedSet::Validation => embedded::VALIDATION,
            ShippedSet::Train => embedded::TRAIN,
        }
    }

    /// The maps and routes, parsed from the embedded bytes.
    ///
    /// ```
    /// let v = lfdnav::shipped::ShippedSet::Validation.map_set().unwrap();
    /// assert_eq!((v.maps().len(), v.routes().len()), (40, 80));
    /// ```
    pub fn map_set(self) -> Result<MapSet> {
        Ok(embedded_set(self.files(), self.name())?)
    }
}

/// The MovingAI benchmark maps `lfdnav unseen` drives by default (`X.map` with its `X*.scen`
/// scenario files; sources and licences in `crates/lfdnav-core/tests/data/movingai/SOURCE.md`):
/// (file name, bytes).
pub fn movingai_files() -> &'static [(&'static str, &'static [u8])] {
    embedded::MOVINGAI
}

/// An embedded set, parsed from the bytes compiled into the module.
fn embedded_set(files: &[(&str, &[u8])], name: &str) -> lfdnav_core::Result<MapSet> {
    let routes_bytes = files.iter().find(|(n, _)| *n == "routes.csv").map(|(_, b)| *b).unwrap_or_default();
    let routes = parse_routes(routes_bytes, format!("<embedded {name}>/routes.csv"))?;
    let mut maps = Vec::new();
    for (file, bytes) in files.iter().filter(|(n, _)| n.ends_with(".png")) {
        let grid = lfdnav_core::io::png::parse_png(bytes, format!("<embedded {name}>/{file}"))?;
        maps.push((file.to_string(), grid));
    }
    // Keep only maps the routes name, in the order they first name them (as MapSet::load does).
    let mut order: Vec<String> = Vec::new();
    for r in &routes {
        if !order.contains(&r.record.map) {
            order.push(r.record.map.clone());
        }
    }
    let mut by_name: std::collections::HashMap<String, lfdnav_core::OccupancyGrid> =
        maps.into_iter().collect();
    let mut ordered = Vec::new();
    for n in order {
        match by_name.remove(&n) {
            Some(g) => ordered.push((n, g)),
            None => {
                return Err(lfdnav_core::Error::Invalid(format!(
                    "embedded {name}: routes name missing map {n}"
                )))
            }
        }
    }
    MapSet::from_parts(ordered, routes.into_iter().map(|r| r.record).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_sets_equal_the_folders() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps");
        for which in [ShippedSet::Validation, ShippedSet::Train] {
            assert_eq!(which.map_set().unwrap(), MapSet::load(root.join(which.name())).unwrap(), "{which:?}");
        }
    }

    #[test]
    fn a_route_naming_a_missing_map_is_an_error() {
        let files: &[(&str, &[u8])] = &[("routes.csv", b"map,sx,sy,gx,gy,heading\nnope.png,0,0,1,1,\n")];
        let e = embedded_set(files, "test").unwrap_err().to_string();
        assert!(e.contains("missing map nope.png"), "{e}");
    }
}
