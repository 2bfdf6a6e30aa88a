//! The map sets of a `reproduce` run — training, validation, and the generated selection and
//! extra validation maps — loaded once for every seed, and the feature set learnt on them.

use crate::error::Result;
use crate::experiments::load_set;
use crate::loaded::refuse_radius_on;
use crate::loaded::LoadedSet;
use crate::model_needs::ModelNeeds;
use crate::shipped::ShippedSet;
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::paper_maps::{
    paper_style_set, ShippedConfig, EXTRA_VALIDATION_STREAM, SELECTION_STREAM, SHIPPED_SEED,
};
use lfdnav_core::robotmap::MapOptions;
use lfdnav_core::teacher::Teacher;

use super::settings::CheckedReproduce;

/// The map sets of a run, loaded (and their worlds built) once for every seed.
pub struct ReproduceSets {
    /// The training maps.
    pub train: LoadedSet,
    /// The validation maps (the paper's 80 episodes by default).
    pub validation: LoadedSet,
    /// The selection maps, when `selection_maps` > 0.
    pub selection: Option<LoadedSet>,
    /// The extra validation maps, when `validation_maps` > 0.
    pub extra: Option<LoadedSet>,
}

/// The feature set the paper's pipeline learns on (the paper's 11).
pub const FEATURES: FeatureSet = FeatureSet::Paper;

impl ReproduceSets {
    /// What the models trained on these sets need: the training maps' sonar range and
    /// [`FEATURES`] (recorded in the files `--save-models` writes).
    pub fn needs(&self) -> ModelNeeds {
        ModelNeeds::new(&self.train.sonar(), FEATURES).taught_by(Teacher::Expert)
    }

    /// Loads the sets `p` asks for.
    pub fn load(p: &CheckedReproduce) -> Result<Self> {
        let sonar = p.sonar();
        let options = MapOptions { robot_radius: p.robot_radius, unknown: p.unknown };
        let train = load_set(p.maps.as_deref(), ShippedSet::Train, sonar, &options)?;
        let validation = load_set(p.maps.as_deref(), ShippedSet::Validation, sonar, &options)?;
        let generated = |n: usize, stream: u64, prefix: &str, what: &str| -> Result<Option<LoadedSet>> {
            if n == 0 {
                return Ok(None);
            }
            refuse_radius_on(what, &options)?;
            let set = paper_style_set(SHIPPED_SEED, stream, n, prefix, &ShippedConfig::default())?;
            Ok(Some(LoadedSet::from_set(set, sonar)?))
        };
        let selection = generated(
            p.selection_maps,
            SELECTION_STREAM,
            "sel",
            "the selection maps (`selection_maps` 0 turns them off)",
        )?;
        let extra =
            generated(p.validation_maps, EXTRA_VALIDATION_STREAM, "val", "the extra validation maps")?;
        Ok(ReproduceSets { train, validation, selection, extra })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_and_extra_validation_maps_are_disjoint_from_training_validation_and_each_other() {
        let p =
            super::super::ReproduceProtocol { selection_maps: 20, validation_maps: 20, ..Default::default() };
        let sets = ReproduceSets::load(&p.check().unwrap()).unwrap();
        let grids = |s: &LoadedSet| s.set.maps().iter().map(|m| m.grid.cells().to_vec()).collect::<Vec<_>>();
        let (train, val) = (grids(&sets.train), grids(&sets.validation));
        let (sel, extra) = (grids(sets.selection.as_ref().unwrap()), grids(sets.extra.as_ref().unwrap()));
        assert_eq!((train.len(), val.len(), sel.len(), extra.len()), (600, 40, 60, 60));
        for g in &sel {
            assert!(!train.contains(g) && !val.contains(g) && !extra.contains(g));
        }
        for g in &extra {
            assert!(!train.contains(g) && !val.contains(g));
        }
        // The paper's two routes on every map; tiers from the names.
        let sel = sets.selection.as_ref().unwrap();
        assert_eq!(sel.n_routes(), 120);
        let tiers: Vec<_> =
            (0..sel.n_routes()).map(|i| crate::tiers::Tier::of_map(sel.map_name(i)).unwrap()).collect();
        assert_eq!(tiers.iter().filter(|&&t| t == crate::tiers::Tier::Hard).count(), 40);
    }
}
