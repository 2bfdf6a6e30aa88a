//! The DAgger rows of `reproduce`, beyond the paper: which models DAgger runs on (`dagger_models`,
//! the best vote resolved), their runs, and the `--set` entries each is handed.

use crate::error::{Context, Result};
use crate::experiments::dagger::{train_loaded, CheckedDagger, DaggerProtocol};
use crate::experiments::Progress;
use crate::report::{DaggerRecord, DaggerRoundRecord, ModelRecord, OutcomeCounts};
use crate::spec::{HyperParams, ModelSpec};
use crate::training::Trained;
use lfdnav_core::episode::EpisodeConfig;
use lfdnav_core::teacher::Teacher;

use super::scoring::drive_sets;
use super::sets::{ReproduceSets, FEATURES};
use super::settings::CheckedReproduce;

/// The specs DAgger runs on: `models` (`dagger_models` parsed) in their order, the best vote
/// (`None`, [`BEST_VOTE`](super::BEST_VOTE)) resolved to the behaviour-cloning vote with the
/// highest selection TR (or validation TR without a selection set; the first in the paper's
/// order on ties), its spec the one it was trained as (`bc_specs`, in the order of `records`). A spec
/// may come twice (the best vote also named): the rows keep their places, so that seeds line up.
fn dagger_specs(
    models: &[Option<ModelSpec>],
    records: &[ModelRecord],
    bc_specs: &[&ModelSpec],
) -> Vec<ModelSpec> {
    // Chosen like `selected`: on the selection episodes when they ran, else on the validation ones.
    let key = |r: &ModelRecord| r.selection_tr.unwrap_or(r.tr);
    let best_vote = records.iter().enumerate().filter(|(_, r)| r.kind != "base").max_by(|x, y| {
        key(x.1).partial_cmp(&key(y.1)).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0))
    });
    models
        .iter()
        .filter_map(|choice| match choice {
            Some(spec) => Some(spec.clone()),
            None => best_vote.and_then(|(i, _)| bc_specs.get(i)).map(|&s| s.clone()),
        })
        .collect()
}

/// Beyond the paper: `p.dagger_rounds` DAgger rounds for each of [`dagger_specs`], validated on
/// the same episodes; round 0 is the behaviour-cloning row's own model.
pub(super) fn dagger_rows(
    p: &CheckedReproduce,
    seed: u64,
    records: &[ModelRecord],
    bc: &[Trained],
    sets: &ReproduceSets,
    config: &EpisodeConfig,
    progress: &dyn Progress,
) -> Result<Vec<DaggerRecord>> {
    if p.dagger_rounds == 0 {
        return Ok(Vec::new());
    }
    let mut rows: Vec<DaggerRecord> = Vec::new();
    let bc_specs: Vec<&ModelSpec> = bc.iter().map(|t| &t.spec).collect();
    for spec in dagger_specs(p.dagger_models(), records, &bc_specs) {
        // The best vote also named: its row again, not a second run.
        if let Some(done) = rows.iter().find(|r| r.spec == spec.to_string()) {
            rows.push(done.clone());
            continue;
        }
        let (set, hyper) = sets_for(&spec, &p.set, p.hyper());
        let t = DaggerProtocol {
            model: spec.clone(),
            iterations: p.dagger_rounds,
            beta_schedule: p.dagger_beta,
            teacher: p.dagger_teacher,
            // The paper's features: round 0 is the behaviour-cloning row's model.
            features: FEATURES,
            set,
            fresh_maps: p.dagger_fresh_maps,
            robot_radius: p.robot_radius,
            unknown: p.unknown,
            seed,
            ..DaggerProtocol::default()
        };
        // Checked with `p` (rounds, β, fresh maps, `set`), so nothing is parsed again.
        let t = CheckedDagger::from_checked_parts(t, hyper, p.sonar());
        // Round 0 is the behaviour-cloning row's own model (fitted on the training split).
        // With another teacher, round 0 is fitted on that teacher's demonstrations instead.
        let initial = (p.dagger_teacher == Teacher::Expert)
            .then(|| bc.iter().find(|b| b.spec == spec).map(|b| b.model.clone()))
            .flatten();
        let trained = train_loaded(spec.clone(), &t, &sets.train, &sets.validation, initial, progress)
            .context_with(|| format!("DAgger of {spec}"))?;
        let (_, mut model) = drive_sets(&spec, &trained.run.model, sets, config)?;
        model.fit_s = trained.run.rounds.last().map(|r| r.fit_s);
        let rounds = trained
            .run
            .rounds
            .iter()
            .map(|r| DaggerRoundRecord {
                round: r.round,
                beta: r.beta,
                rows: r.rows,
                fit_s: r.fit_s,
                tr: r.validation.tr,
                outcomes: OutcomeCounts::from(&r.validation),
            })
            .collect();
        rows.push(DaggerRecord {
            spec: spec.to_string(),
            beta_schedule: trained.beta.to_string(),
            teacher: trained.teacher,
            rounds,
            model,
        });
    }
    Ok(rows)
}

/// The `set` entries that apply to a member of `spec`, as text and parsed (`hyper` is `sets`
/// parsed, one entry per string in order): the paper's run has all four learners; a DAgger run
/// of one of them must not be handed the others' keys.
fn sets_for(spec: &ModelSpec, sets: &[String], hyper: &HyperParams) -> (Vec<String>, HyperParams) {
    let members = spec.members();
    let (text, entries) = sets
        .iter()
        .zip(&hyper.entries)
        .filter(|(_, (learner, key, _))| match learner {
            Some(l) => members.contains(l),
            None => members.iter().any(|&b| b.defaults().contains_key(key.as_str())),
        })
        .map(|(s, e)| (s.clone(), e.clone()))
        .unzip();
    (text, HyperParams { entries })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_best_vote_is_resolved_on_the_selection_episodes_and_keeps_its_place() {
        let record = |kind: &str, members: &[&str], tr: f64, selection_tr: f64| ModelRecord {
            kind: kind.into(),
            members: members.iter().map(|m| m.to_string()).collect(),
            tr,
            selection_tr: Some(selection_tr),
            ..ModelRecord::default()
        };
        let records = [
            record("base", &["rf"], 99.0, 99.0),
            record("hard", &["rf", "xgb"], 99.0, 80.0),
            record("soft", &["rf", "ada"], 70.0, 90.0),
        ];
        let spec = |s: &str| ModelSpec::parse(s).unwrap();
        let bc = [spec("rf"), spec("hard:rf+xgb"), spec("soft:rf+ada")];
        let bc: Vec<&ModelSpec> = bc.iter().collect();
        let models = [Some(spec("xgb")), None, Some(spec("soft:rf+ada"))];
        let specs: Vec<String> = dagger_specs(&models, &records, &bc).iter().map(|s| s.to_string()).collect();
        assert_eq!(specs, ["xgb", "soft:rf+ada", "soft:rf+ada"]);
    }

    #[test]
    fn sets_for_keeps_only_the_keys_of_the_members() {
        let spec = ModelSpec::parse("rf").unwrap();
        let sets = ["rf.n_estimators=5".to_string(), "xgb.max_depth=3".into(), "max_features=0.5".into()];
        let (text, hyper) = sets_for(&spec, &sets, &HyperParams::parse(&sets).unwrap());
        assert_eq!(text, ["rf.n_estimators=5", "max_features=0.5"]);
        assert_eq!(hyper, HyperParams::parse(&text).unwrap());
    }
}
