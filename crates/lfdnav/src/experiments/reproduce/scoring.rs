//! A model or a sensor-only baseline driven on every set of a `reproduce` run: its validation
//! episodes and its record (tiers, selection TR, extra validation scores).

use crate::error::Result;
use crate::evaluation::{model_record, run_baseline, run_model, scores};
use crate::loaded::LoadedSet;
use crate::report::ModelRecord;
use crate::spec::ModelSpec;
use crate::tiers::{SetScores, Tiers};
use lfdnav_core::baseline::Baseline;
use lfdnav_core::episode::{EpisodeConfig, EpisodeResult};

use super::sets::ReproduceSets;

/// `model` (of `spec`) on every set of `sets`: its validation episodes, and its record with the
/// tiers, the selection TR and the extra validation scores.
pub(super) fn drive_sets(
    spec: &ModelSpec,
    model: &lfdnav_ml::persist::Model,
    sets: &ReproduceSets,
    config: &EpisodeConfig,
) -> Result<(Vec<EpisodeResult>, ModelRecord)> {
    scored_on_sets(spec.name(), spec.kind(), member_tokens(spec), sets, |set| run_model(set, model, config))
}

/// A record of `drive` (a model or a baseline driving a set) on every set of `sets`, with the
/// validation episodes.
fn scored_on_sets(
    name: String,
    kind: &str,
    members: Vec<String>,
    sets: &ReproduceSets,
    drive: impl Fn(&LoadedSet) -> Result<Vec<EpisodeResult>>,
) -> Result<(Vec<EpisodeResult>, ModelRecord)> {
    let results = drive(&sets.validation)?;
    let mut rec = model_record(name, kind, members, &results);
    rec.tiers = Some(Tiers::of(&sets.validation, &results)).filter(|t| !t.is_empty());
    if let Some(sel) = &sets.selection {
        rec.selection_tr = Some(scores(&drive(sel)?).tr);
    }
    if let Some(x) = &sets.extra {
        rec.extra_validation = Some(SetScores::of(x, &drive(x)?));
    }
    Ok((results, rec))
}

/// The sensor-only baselines (Bug2, replanning on the sensed map) on every set, beside the
/// learned models; none for a robot with a radius (they plan for the point robot).
pub(super) fn baseline_rows(sets: &ReproduceSets, config: &EpisodeConfig) -> Result<Vec<ModelRecord>> {
    if !crate::experiments::is_point_robot(&sets.validation) {
        return Ok(Vec::new());
    }
    [Baseline::Bug2, Baseline::Replan]
        .into_iter()
        .map(|b| {
            let (_, rec) = scored_on_sets(b.name().into(), "baseline", Vec::new(), sets, |set| {
                run_baseline(set, b, config)
            })?;
            Ok(rec)
        })
        .collect()
}

/// A spec's member tokens (`rf`, `xgb`, ...).
fn member_tokens(spec: &ModelSpec) -> Vec<String> {
    spec.members().iter().map(|b| b.token().to_string()).collect()
}
