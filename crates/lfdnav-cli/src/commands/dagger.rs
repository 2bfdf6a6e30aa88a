//! `lfdnav dagger`: behaviour cloning on `maps/train`, then DAgger rounds; TR on
//! `maps/validation` per round. Also the training/loading step shared by `robustness` and
//! `unseen`.

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result};
use lfdnav_core::dagger::{dagger, BetaSchedule, DaggerConfig, DaggerRun, FreshMaps, RoundRecord};
use lfdnav_core::demos::{DemoRow, DemoSource};
use lfdnav_core::episode::{EpisodeConfig, Policy, Summary};
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::SonarConfig;
use lfdnav_ml::persist::Model;
use lfdnav_ml::Dataset;

use crate::args::{DaggerArgs, DaggerTrainArgs, WorldArgs};
use crate::data::N_ACTIONS;
use crate::evaluation::run_model;
use crate::models::{check_policy_model, compose, fit_bases, load_model, ClassifierPolicy};
use crate::output::{fmt_f, out, outln, print_json, write_atomic, write_json, Table};
use crate::plots::{lines, Series};
use crate::spec::{HyperParams, ModelSpec};
use crate::worlds::{sonar_config, LoadedSet};

/// The rows of a DAgger aggregate as an ml data set on the features of `set` (the memory set
/// needs every row's [`DemoRow::memory`]).
pub fn rows_dataset(rows: &[DemoRow], set: FeatureSet) -> Result<Dataset> {
    let mut features = Vec::with_capacity(rows.len() * set.len());
    let mut labels = Vec::with_capacity(rows.len());
    for r in rows {
        let memory = match (set, r.memory) {
            (_, Some(m)) => m,
            (FeatureSet::Paper, None) => Default::default(),
            (FeatureSet::Memory, None) => anyhow::bail!(
                "map {} route {} step {}: the row has no memory (prev, visits)",
                r.map,
                r.route,
                r.step
            ),
        };
        set.extend_row(&r.features, memory, &mut features);
        labels.push(r.action.index() as u32);
    }
    Ok(Dataset::new(features, set.len(), labels, N_ACTIONS)?)
}

/// A finished DAgger training: the run and the sonar model it used.
pub struct Trained {
    /// The spec trained.
    pub spec: ModelSpec,
    /// The β schedule.
    pub beta: BetaSchedule,
    /// The feature set the models learn on.
    pub features: FeatureSet,
    /// Rounds, data and the round-0 and final models.
    pub run: DaggerRun<Model>,
    /// The sensor model (a model must be evaluated with the range it was trained on).
    pub sonar: SonarConfig,
}

/// A model as a boxed robot policy.
fn classifier_policy(m: &Model) -> Box<dyn Policy + '_> {
    Box::new(ClassifierPolicy(m))
}

/// Trains `t.model` by DAgger on `maps/train`, scoring each round on `maps/validation`.
/// Progress lines go to stderr unless `quiet`.
pub fn train(t: &DaggerTrainArgs, world: &WorldArgs, seed: u64, quiet: bool) -> Result<Trained> {
    let spec = ModelSpec::parse(&t.model)?;
    let sonar = sonar_config(world)?;
    let train_set = LoadedSet::load(&t.maps.join("train"), None, sonar)?;
    let val = LoadedSet::load(&t.maps.join("validation"), None, sonar)?;
    train_loaded(spec, t, &train_set, &val, seed, quiet, None)
}

/// [`train`] on map sets already loaded (with the same sonar model): DAgger of `spec` with the
/// hyper-parameters, rounds, β schedule and rollout perturbation of `t` (its `model` and `maps`
/// are not read). With `initial`, round 0's model is that one (already fitted, e.g. on a split of
/// the demonstrations) instead of a fit on all the demonstrations.
pub fn train_loaded(
    spec: ModelSpec,
    t: &DaggerTrainArgs,
    train_set: &LoadedSet,
    val: &LoadedSet,
    seed: u64,
    quiet: bool,
    initial: Option<Model>,
) -> Result<Trained> {
    let hyper = HyperParams::parse(&t.set)?;
    let beta: BetaSchedule = t.beta_schedule.parse().context("--beta-schedule")?;
    let features: FeatureSet = t.features.parse().context("--features")?;
    anyhow::ensure!(t.fresh_maps == 0 || t.fresh_routes >= 1, "--fresh-routes must be at least 1");
    anyhow::ensure!(
        t.fresh_narrow == 0 || t.fresh_maps > 0,
        "--fresh-narrow {} needs --fresh-maps K (K ≥ 1): the narrow maps are added to the fresh maps",
        t.fresh_narrow
    );
    let sonar = *train_set.worlds.first().map(|w| w.sonar_config()).unwrap_or(&SonarConfig::default());
    let names: Vec<String> = train_set.set.maps().iter().map(|m| m.name.clone()).collect();
    let per_map: Vec<Vec<lfdnav_core::Route>> = (0..names.len())
        .map(|m| train_set.set.routes().iter().filter(|r| r.map == m).map(|r| r.route).collect())
        .collect();
    let sources: Vec<DemoSource> = (0..names.len())
        .map(|m| DemoSource { map: &names[m], world: &train_set.worlds[m], routes: &per_map[m] })
        .collect();
    let config = DaggerConfig {
        iterations: t.iterations,
        beta,
        episode: EpisodeConfig {
            seed,
            slip: t.rollout_slip,
            noise_sigma: Some(t.rollout_sigma),
            ..EpisodeConfig::default()
        },
        seed,
        fresh_maps: (t.fresh_maps > 0).then_some(FreshMaps {
            maps_per_category: t.fresh_maps,
            routes_per_map: t.fresh_routes,
            narrow_maps: t.fresh_narrow,
        }),
    };
    let bases = spec.members();
    let mut initial = initial;
    let fit = |rows: &[DemoRow]| -> Result<Model> {
        if let Some(m) = initial.take() {
            return Ok(m);
        }
        let data = rows_dataset(rows, features)?;
        let fitted = fit_bases(&bases, &data, &hyper, seed)?;
        Ok(compose(&spec, &fitted)?.0)
    };
    let val_config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let validate = |round: usize, m: &Model| -> Result<Summary> {
        let s = Summary::from_results(&run_model(val, m, &val_config)?);
        if !quiet {
            let mut err = std::io::stderr().lock();
            let _ = writeln!(
                err,
                "dagger {} ({features} features): round {round}: validation TR {:.2}% ({} collisions, {} loops, {} step limits)",
                spec.name(),
                s.tr,
                s.collisions,
                s.loops,
                s.step_limits
            );
        }
        Ok(s)
    };
    let run = dagger(&sources, &config, fit, classifier_policy, validate)?;
    Ok(Trained { spec, beta, features, run, sonar })
}

/// The behaviour-cloning and DAgger models (and sonar model) from `dir` written by
/// `lfdnav dagger --out dir`, or freshly trained when `dir` is `None`.
pub fn load_or_train(
    dir: Option<&Path>,
    t: &DaggerTrainArgs,
    world: &WorldArgs,
    seed: u64,
    quiet: bool,
) -> Result<(Model, Model, SonarConfig)> {
    match dir {
        None => {
            let tr = train(t, world, seed, quiet)?;
            Ok((tr.run.behaviour_cloning, tr.run.model, tr.sonar))
        }
        Some(dir) => {
            let load = |name: &str| -> Result<Model> {
                let p = dir.join(name);
                let m = load_model(&p)?;
                check_policy_model(&m, &p)?;
                Ok(m)
            };
            let mut world = world.clone();
            if world.sonar_range.is_none() {
                let meta = dir.join("dagger.json");
                if let Ok(text) = std::fs::read_to_string(&meta) {
                    let v: serde_json::Value =
                        serde_json::from_str(&text).with_context(|| format!("{}", meta.display()))?;
                    world.sonar_range = v.get("sonar_range").and_then(|r| r.as_f64()).map(|r| r as f32);
                }
            }
            Ok((load("bc.json")?, load("model.json")?, sonar_config(&world)?))
        }
    }
}

/// `rounds.csv`: one line per round.
pub fn rounds_csv(rounds: &[RoundRecord]) -> String {
    let mut s =
        String::from("round,beta,rows,fit_s,tr,collisions,loops,step_limits,new_rows,rollout_s,rollout_tr\n");
    for r in rounds {
        s.push_str(&format!(
            "{},{},{},{:.3},{},{},{},{},{},{:.3},{}\n",
            r.round,
            r.beta,
            r.rows,
            r.fit_s,
            r.validation.tr,
            r.validation.collisions,
            r.validation.loops,
            r.validation.step_limits,
            r.new_rows,
            r.rollout_s,
            r.rollouts.tr
        ));
    }
    s
}

/// Prints the per-round table.
pub fn print_rounds(rounds: &[RoundRecord]) -> Result<()> {
    let mut t = Table::new([
        "round",
        "beta",
        "rows",
        "new rows",
        "rollout s",
        "fit s",
        "train TR %",
        "val TR %",
        "collision",
        "loop",
        "step limit",
    ]);
    for r in rounds {
        t.row([
            r.round.to_string(),
            fmt_f(r.beta, 4),
            r.rows.to_string(),
            r.new_rows.to_string(),
            fmt_f(r.rollout_s, 2),
            fmt_f(r.fit_s, 2),
            fmt_f(r.rollouts.tr, 2),
            fmt_f(r.validation.tr, 2),
            r.validation.collisions.to_string(),
            r.validation.loops.to_string(),
            r.validation.step_limits.to_string(),
        ]);
    }
    out!("{}", t.render());
    Ok(())
}

/// Runs `lfdnav dagger`.
pub fn run(a: DaggerArgs) -> Result<ExitCode> {
    let trained = train(&a.train, &a.world, a.seed, a.json)?;
    let rounds = &trained.run.rounds;
    let meta = serde_json::json!({
        "lfdnav_version": env!("CARGO_PKG_VERSION"),
        "model": trained.spec.to_string(),
        "name": trained.spec.name(),
        "iterations": a.train.iterations,
        "beta_schedule": trained.beta.to_string(),
        "features": trained.features,
        "feature_names": trained.features.names(),
        "rollout_slip": a.train.rollout_slip,
        "rollout_sigma": a.train.rollout_sigma,
        "fresh_maps": a.train.fresh_maps,
        "fresh_routes": a.train.fresh_routes,
        "fresh_narrow": a.train.fresh_narrow,
        "seed": a.seed,
        "sonar_range": trained.sonar.max_range,
        "maps": a.train.maps,
        "rounds": rounds,
    });
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        lfdnav_ml::persist::save(&trained.run.model, &dir.join("model.json"))?;
        lfdnav_ml::persist::save(&trained.run.behaviour_cloning, &dir.join("bc.json"))?;
        let csv = rounds_csv(rounds);
        write_atomic(&dir.join("rounds.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
        write_json(&dir.join("dagger.json"), &meta)?;
        if a.save_data {
            lfdnav_core::demos::write_demos_csv(&dir.join("data.csv"), &trained.run.data.rows)?;
        }
        let xs: Vec<f64> = rounds.iter().map(|r| r.round as f64).collect();
        let series = [
            Series { name: "validation TR".into(), values: rounds.iter().map(|r| r.validation.tr).collect() },
            Series {
                name: "training rollouts TR (mixture)".into(),
                values: rounds.iter().map(|r| r.rollouts.tr).collect(),
            },
        ];
        lines(
            &dir.join("rounds.png"),
            &format!("DAgger {}: TR against round", trained.spec.name()),
            "round (0 = behaviour cloning)",
            "TR %",
            &xs,
            &series,
        )?;
    }
    if a.json {
        print_json(&meta)?;
    } else {
        outln!(
            "DAgger {} ({}), beta {}, {} features, validation {}",
            trained.spec.name(),
            trained.spec,
            trained.beta,
            trained.features,
            a.train.maps.join("validation").display()
        );
        print_rounds(rounds)?;
        if let Some(dir) = &a.out {
            outln!("wrote {}/{{model.json,bc.json,rounds.csv,rounds.png,dagger.json}}", dir.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lfdnav_core::{Action, MemoryState};

    fn summary(tr: f64, collisions: usize) -> Summary {
        Summary {
            episodes: 4,
            successes: (tr / 25.0) as usize,
            collisions,
            loops: 0,
            step_limits: 0,
            tr,
            te: None,
            tp: None,
        }
    }

    #[test]
    fn rows_become_a_dataset_in_order() {
        let memory = Some(MemoryState { prev: Some(Action::Right45), visits: 2 });
        let row = |a: Action, x: f32| DemoRow {
            map: "m".into(),
            route: 0,
            step: 0,
            features: [x; 11],
            memory,
            action: a,
        };
        let rows = [row(Action::Left90, 1.0), row(Action::Back, 2.5)];
        let d = rows_dataset(&rows, FeatureSet::Paper).unwrap();
        assert_eq!((d.n_rows(), d.n_features(), d.n_classes()), (2, 11, 8));
        assert_eq!(d.labels(), &[3, 7]);
        assert_eq!(d.features().row(1), &[2.5; 11]);
        let d = rows_dataset(&rows, FeatureSet::Memory).unwrap();
        assert_eq!(d.n_features(), 13);
        assert_eq!(&d.features().row(1)[10..], &[2.5, 1.0, 2.0]);
        let old = DemoRow { memory: None, ..row(Action::Back, 1.0) };
        assert_eq!(rows_dataset(std::slice::from_ref(&old), FeatureSet::Paper).unwrap().n_features(), 11);
        let e = rows_dataset(&[old], FeatureSet::Memory).unwrap_err().to_string();
        assert!(e.contains("no memory"), "{e}");
    }

    #[test]
    fn rounds_csv_has_one_line_per_round() {
        let rec = |round, tr, collisions| RoundRecord {
            round,
            beta: 0.5f64.powi(round as i32),
            new_rows: 10,
            rows: 10 * (round + 1),
            rollout_s: 0.25,
            fit_s: 1.5,
            rollouts: summary(100.0, 0),
            validation: summary(tr, collisions),
        };
        let csv = rounds_csv(&[rec(0, 50.0, 2), rec(1, 75.0, 1)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "round,beta,rows,fit_s,tr,collisions,loops,step_limits,new_rows,rollout_s,rollout_tr"
        );
        assert_eq!(lines[1], "0,1,10,1.500,50,2,0,0,10,0.250,100");
        assert_eq!(lines[2], "1,0.5,20,1.500,75,1,0,0,10,0.250,100");
        assert_eq!(lines.len(), 3);
    }
}
