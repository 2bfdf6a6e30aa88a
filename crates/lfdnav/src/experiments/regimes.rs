//! `lfdnav regimes`: where a learned policy is the better choice and where it is not — one table
//! of map family × map size × sonar noise → TR, TP and µs/step for the A\* expert (the full map),
//! the replanner on the sensed map and Bug2 (the sonars only), and every learned policy given:
//! for each `lfdnav dagger --out` folder, its behaviour-cloning model, its DAgger model and its
//! distilled tree, each on the feature set its file records.
//!
//! The families ([`crate::families`]) at the paper's size are the shipped validation set, the
//! generated rooms, mazes and narrow maps and the MovingAI maps ([`REGIMES_FAMILIES`]); each size
//! `N` of `sizes` adds the paper-style family at `N`×`N` ([`Family::PaperStyle`]: obstacle
//! counts scaled by the area, the paper's two routes per map). Every family runs at every σ of
//! `sigmas`; the episodes of one row all share the run's seed, so each policy meets the same
//! noise on the same routes.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{bad_setting, Context, Result};
use crate::evaluation::{run_baseline, run_model_on, us_per_step};
use crate::experiments::Progress;
use crate::families::{Family, FamilySettings, PAPER_STYLE_SIZES};
use crate::loaded::LoadedSet;
use crate::model_file::load_policy_model;
use crate::model_needs::sonar_for;
use lfdnav_core::baseline::Baseline;
use lfdnav_core::episode::{derive_seed, EpisodeConfig, EpisodeResult, Summary};
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::paper_maps::{MAX_SIZE, MIN_SIZE};
use lfdnav_core::teacher::Teacher;
use lfdnav_core::{SonarConfig, SonarNoise};
use lfdnav_ml::persist::Model;

/// The families `lfdnav regimes` runs at the paper's size, in its table's order (then the
/// paper-style family of each size of `sizes`).
pub const REGIMES_FAMILIES: [Family; 5] =
    [Family::Validation, Family::Rooms, Family::Maze, Family::Narrow, Family::MovingAi];

/// The most sizes or noise levels a run takes.
pub const MAX_GRID: usize = 16;

/// `lfdnav regimes`'s configuration (field names and defaults those of its flags; with the
/// `clap` feature it derives `clap::Args`, the seed being a flag every command has, set by the
/// front end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct RegimesProtocol {
    /// The learned policies: `NAME=DIR` of `lfdnav dagger --out` folders (`bc.json`,
    /// `model.json`, and `distilled.json` when there).
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "models",
            value_name = "NAME=DIR",
            help = "A learned policy folder, `NAME=DIR` (what `lfdnav dagger --out DIR` wrote: its behaviour-cloning, DAgger and distilled models are rows `NAME bc`, `NAME dagger`, `NAME distilled`). Repeatable; none: the planners alone"
        )
    )]
    pub models: Vec<String>,
    /// Map sides of the paper-style sets, cells (each in 16..=4096).
    #[cfg_attr(feature = "clap", arg(long, value_delimiter = ',', default_values_t = RegimesProtocol::default().sizes,
        help = "Map sides of the paper-style sets, comma-separated (16 to 4096)"))]
    pub sizes: Vec<usize>,
    /// Sonar noise σ values (fraction of the range), each in `[0, 1]`.
    #[cfg_attr(feature = "clap", arg(long, value_delimiter = ',', default_values_t = RegimesProtocol::default().sigmas,
        help = "Sonar noise σ values (fraction of the range), comma-separated"))]
    pub sigmas: Vec<f32>,
    /// Sonar noise models measured beside the `sigmas` ([`lfdnav_core::SonarNoise`]: a preset or
    /// `key=value` pairs), each a row of its own.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "sonar-noise",
            value_name = "MODEL",
            help = "Sonar noise models measured beside the `--sigmas`: a preset (clean, indoor, harsh) or key=value pairs (docs/sonar-noise.md). Repeatable"
        )
    )]
    pub sonar_noise: Vec<SonarNoise>,
    /// Generated maps per family (rooms, maze, narrow) and per tier of a sized set.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = RegimesProtocol::default().maps_per_family,
        help = "Generated maps per family (rooms, maze, narrow) and per tier of a sized set"))]
    pub maps_per_family: usize,
    /// Random routes per generated rooms, maze or narrow map.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = RegimesProtocol::default().routes_per_map,
        help = "Random routes per generated rooms, maze or narrow map"))]
    pub routes_per_map: usize,
    /// Scenario queries per MovingAI map.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = RegimesProtocol::default().queries_per_map,
        help = "Scenario queries per MovingAI map"))]
    pub queries_per_map: usize,
    /// Seed of the generated maps, routes and episodes.
    #[cfg_attr(feature = "clap", arg(skip))]
    pub seed: u64,
}

impl Default for RegimesProtocol {
    fn default() -> Self {
        RegimesProtocol {
            models: Vec::new(),
            sizes: PAPER_STYLE_SIZES.to_vec(),
            sigmas: vec![0.0, 0.5],
            sonar_noise: Vec::new(),
            maps_per_family: 10,
            routes_per_map: 2,
            queries_per_map: 12,
            seed: 0,
        }
    }
}

/// One row of the table: a family at a size and a noise level, driven by one policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeRow {
    /// The family: `validation`, `rooms`, `maze`, `narrow`, `movingai` or `paper`.
    pub family: String,
    /// The maps' side, cells (the largest side for MovingAI maps).
    pub size: usize,
    /// Sonar noise σ (0 for a row of a noise model).
    pub sigma: f32,
    /// The sonar noise model of the row, when it is one of `sonar_noise` (its text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sonar_noise: Option<SonarNoise>,
    /// The policy: `expert`, `replan`, `bug2`, or `NAME bc`, `NAME dagger`, `NAME distilled`.
    pub policy: String,
    /// Who labelled a learned policy's states (`None` for the planners).
    pub teacher: Option<Teacher>,
    /// The feature set a learned policy reads (`None` for the planners).
    pub features: Option<FeatureSet>,
    /// The sonar noise a learned policy was trained under, as its model file records it (`None`
    /// for the planners and for a policy trained clean). The table measures every policy at
    /// every noise level on purpose, so a policy met under another noise than its own is a row,
    /// not an error; this says which rows those are.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trained_noise: Option<SonarNoise>,
    /// Episodes.
    pub episodes: usize,
    /// Success rate, percent.
    pub tr: f64,
    /// Mean path length of the successful episodes, cells.
    pub tp: Option<f64>,
    /// Microseconds per step over all the episodes.
    pub us_per_step: Option<f64>,
    /// Collisions.
    pub collisions: usize,
    /// Loops.
    pub loops: usize,
    /// Step limits.
    pub step_limits: usize,
}

/// What `lfdnav regimes --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimesReport {
    /// The version of lfdnav that ran.
    pub lfdnav_version: String,
    /// The settings.
    pub protocol: RegimesProtocol,
    /// Every row: family by family (sizes in order), σ by σ, the planners first.
    pub rows: Vec<RegimeRow>,
}

/// A learned policy of a model folder.
struct Learned {
    name: String,
    model: Model,
    features: FeatureSet,
    teacher: Option<Teacher>,
    /// The sonar noise it was trained under (`None`: clean).
    noise: Option<SonarNoise>,
}

/// The policies of the `NAME=DIR` entries, and the sonar model they were all trained with.
fn load_folders(entries: &[String]) -> Result<(Vec<Learned>, SonarConfig)> {
    let mut learned = Vec::new();
    let mut needs = Vec::new();
    let mut paths: Vec<PathBuf> = Vec::new();
    for entry in entries {
        let Some((name, dir)) = entry.split_once('=').filter(|(n, d)| !n.trim().is_empty() && !d.is_empty())
        else {
            bad_setting!("models", "`{entry}`: give NAME=DIR, a name and an `lfdnav dagger --out` folder");
        };
        if learned.iter().any(|l: &Learned| l.name.starts_with(&format!("{} ", name.trim()))) {
            bad_setting!("models", "`{entry}`: the name {} is given twice", name.trim());
        }
        let dir = Path::new(dir);
        for (file, kind, needed) in
            [("bc.json", "bc", true), ("model.json", "dagger", true), ("distilled.json", "distilled", false)]
        {
            let path = dir.join(file);
            if !needed && !path.exists() {
                continue;
            }
            let p = load_policy_model(&path)?;
            needs.push(p.needs);
            paths.push(path);
            learned.push(Learned {
                name: format!("{} {kind}", name.trim()),
                model: p.model,
                features: p.needs.features,
                teacher: p.needs.teacher,
                noise: p.needs.sonar_noise.filter(|n| !n.is_clean()),
            });
        }
    }
    let pairs: Vec<(&Path, _)> = paths.iter().map(PathBuf::as_path).zip(needs).collect();
    Ok((learned, sonar_for(&pairs, None)?))
}

impl RegimesProtocol {
    /// The settings of the families: this run's counts and seed, the point robot, the shipped
    /// MovingAI maps.
    pub fn family_settings(&self) -> FamilySettings {
        FamilySettings {
            maps_per_family: self.maps_per_family,
            routes_per_map: self.routes_per_map,
            queries_per_map: self.queries_per_map,
            seed: self.seed,
            ..FamilySettings::default()
        }
    }
}

/// Checks the settings that need no maps.
fn check(p: &RegimesProtocol) -> Result<()> {
    use crate::run::limits::check_count;
    p.family_settings().check()?;
    check_count("sizes", p.sizes.len(), MAX_GRID)?;
    check_count("sigmas", p.sigmas.len(), MAX_GRID)?;
    if let Some(n) = p.sizes.iter().find(|n| !(MIN_SIZE..=MAX_SIZE).contains(*n)) {
        bad_setting!("sizes", "take map sides of {MIN_SIZE} to {MAX_SIZE} cells, got {n}");
    }
    if let Some(s) = p.sigmas.iter().find(|s| !(0.0..=1.0).contains(*s)) {
        bad_setting!("sigmas", "take values in 0..=1, got {s}");
    }
    check_count("sonar_noise", p.sonar_noise.len(), MAX_GRID)?;
    for m in &p.sonar_noise {
        crate::run::settings::check_sonar_noise("sonar_noise", m)?;
    }
    Ok(())
}

/// The families of the run, each with its report name (`paper` for every paper-style size) and
/// its maps' side (the largest side for MovingAI maps).
fn families(p: &RegimesProtocol, sonar: SonarConfig) -> Result<Vec<(String, usize, LoadedSet)>> {
    let settings = p.family_settings();
    let sized = p.sizes.iter().map(|&n| Family::PaperStyle(n));
    let mut out = Vec::new();
    for family in REGIMES_FAMILIES.into_iter().chain(sized) {
        let set = family.loaded(&settings, sonar)?;
        let side = family.side().unwrap_or_else(|| {
            set.set.maps().iter().map(|m| m.grid.width().max(m.grid.height())).max().unwrap_or(0)
        });
        let name = match family {
            Family::PaperStyle(_) => "paper".to_string(),
            f => f.name(),
        };
        out.push((name, side, set));
    }
    Ok(out)
}

/// Runs the table.
pub fn regimes(p: &RegimesProtocol, progress: &dyn Progress) -> Result<RegimesReport> {
    check(p)?;
    let (learned, sonar) = load_folders(&p.models)?;
    progress.stage("map families", 0);
    let families = families(p, sonar)?;
    progress.finish();
    let planners = [
        ("expert", Baseline::Expert),
        ("belief", Baseline::Belief),
        ("replan", Baseline::Replan),
        ("bug2", Baseline::Bug2),
    ];
    // The noise levels: each σ, then each model of `sonar_noise`.
    let levels: Vec<(f32, Option<SonarNoise>)> =
        p.sigmas.iter().map(|&s| (s, None)).chain(p.sonar_noise.iter().map(|&m| (0.0, Some(m)))).collect();
    progress.stage("rows", (families.len() * levels.len() * (planners.len() + learned.len())) as u64);
    let mut rows = Vec::new();
    for (fi, (family, size, set)) in families.iter().enumerate() {
        for (si, &(sigma, model)) in levels.iter().enumerate() {
            // One seed per family and noise level: every policy meets the same noise there.
            let config = EpisodeConfig {
                noise_sigma: Some(sigma),
                sonar_noise: model.unwrap_or(SonarNoise::CLEAN),
                seed: derive_seed(p.seed, (fi as u64) << 16 | si as u64),
                ..EpisodeConfig::default()
            };
            let row = |policy: String, teacher, features, trained_noise, results: &[EpisodeResult]| {
                let s = Summary::from_results(results);
                RegimeRow {
                    family: family.clone(),
                    size: *size,
                    sigma,
                    sonar_noise: model,
                    policy,
                    teacher,
                    features,
                    trained_noise,
                    episodes: s.episodes,
                    tr: s.tr,
                    tp: s.tp,
                    us_per_step: us_per_step(results),
                    collisions: s.collisions,
                    loops: s.loops,
                    step_limits: s.step_limits,
                }
            };
            for (name, b) in planners {
                rows.push(row(name.into(), None, None, None, &run_baseline(set, b, &config)?));
                progress.advance();
            }
            for l in &learned {
                let results = run_model_on(set, &l.model, l.features, &config)
                    .context_with(|| format!("{} on {family}", l.name))?;
                rows.push(row(l.name.clone(), l.teacher, Some(l.features), l.noise, &results));
                progress.advance();
            }
        }
    }
    progress.finish();
    Ok(RegimesReport { lfdnav_version: env!("CARGO_PKG_VERSION").into(), protocol: p.clone(), rows })
}

/// The noise column of a row: its model's text, else its σ.
pub fn noise_label(r: &RegimeRow) -> String {
    r.sonar_noise.map_or_else(|| r.sigma.to_string(), |m| m.to_string())
}

/// `regimes.csv`: one line per row (with a last column `sonar_noise`, quoted, when a row is a
/// noise model's).
pub fn regimes_csv(rows: &[RegimeRow]) -> String {
    let mut csv = String::from(
        "family,size,sigma,policy,teacher,features,episodes,tr,tp,us_per_step,collisions,loops,step_limits\n",
    );
    let models = rows.iter().any(|r| r.sonar_noise.is_some());
    if models {
        csv.pop();
        csv.push_str(",sonar_noise\n");
    }
    let opt = |v: Option<f64>, d: usize| v.map_or(String::new(), |v| format!("{v:.d$}"));
    for r in rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.family,
            r.size,
            r.sigma,
            r.policy,
            r.teacher.map_or(String::new(), |t| t.to_string()),
            r.features.map_or(String::new(), |f| f.to_string()),
            r.episodes,
            r.tr,
            opt(r.tp, 3),
            opt(r.us_per_step, 3),
            r.collisions,
            r.loops,
            r.step_limits
        ));
        if models {
            csv.push_str(&format!(",\"{}\"", r.sonar_noise.map_or(String::new(), |m| m.to_string())));
        }
        csv.push('\n');
    }
    csv
}

/// `regimes.md`: for each family, size and σ, each policy's TR and µs/step (`TR % / µs`), the
/// planners first, with the command that made it.
pub fn regimes_md(report: &RegimesReport, command: &str) -> String {
    let mut md = format!(
        "# Where learning wins: TR % / µs per step\n\nWritten by `{command}` (lfdnav {}). Each cell is \
         the policy's success rate on the family's episodes and its microseconds per step over them \
         (the episode step and the policy's decision; one machine, one run).\n\n",
        report.lfdnav_version
    );
    let cells = report.rows.iter().map(|r| {
        let us = r.us_per_step.map_or("–".into(), |v| format!("{v:.1}"));
        (TableCell::of(r), format!("{:.1} / {us}", r.tr))
    });
    md.push_str(&table_md("σ", cells.collect()));
    md
}

/// Where a row of a regimes table stands: its family, size and noise level, its policy (what
/// the legend says of it) and its episodes.
pub(crate) struct TableCell<'a> {
    pub(crate) family: &'a str,
    pub(crate) size: usize,
    pub(crate) noise: String,
    pub(crate) episodes: usize,
    pub(crate) policy: &'a str,
    pub(crate) teacher: Option<Teacher>,
    pub(crate) features: Option<FeatureSet>,
    pub(crate) trained_noise: Option<SonarNoise>,
}

impl<'a> TableCell<'a> {
    fn of(r: &'a RegimeRow) -> Self {
        TableCell {
            family: &r.family,
            size: r.size,
            noise: noise_label(r),
            episodes: r.episodes,
            policy: &r.policy,
            teacher: r.teacher,
            features: r.features,
            trained_noise: r.trained_noise,
        }
    }
}

/// The table of `cells` (each with its text): a line per family, size and noise level (in the
/// order they first come), a column per policy (likewise), `–` where a policy has no cell; then
/// the legend of the policies ([`legend`]).
pub(crate) fn table_md(noise_header: &str, cells: Vec<(TableCell<'_>, String)>) -> String {
    let mut policies: Vec<&str> = Vec::new();
    let mut lines: Vec<(&str, usize, &str)> = Vec::new();
    for (c, _) in &cells {
        if !policies.contains(&c.policy) {
            policies.push(c.policy);
        }
        let k = (c.family, c.size, c.noise.as_str());
        if !lines.contains(&k) {
            lines.push(k);
        }
    }
    let mut md = format!("| family | size | {noise_header} | episodes |");
    for p in &policies {
        md.push_str(&format!(" {p} |"));
    }
    md.push_str("\n|---|---:|---:|---:|");
    md.push_str(&"---:|".repeat(policies.len()));
    md.push('\n');
    for (family, size, noise) in lines {
        let here: Vec<&(TableCell<'_>, String)> = cells
            .iter()
            .filter(|(c, _)| (c.family, c.size, c.noise.as_str()) == (family, size, noise))
            .collect();
        let episodes = here.first().map_or(0, |(c, _)| c.episodes);
        md.push_str(&format!("| {family} | {size} | {noise} | {episodes} |"));
        for p in &policies {
            match here.iter().find(|(c, _)| c.policy == *p) {
                Some((_, text)) => md.push_str(&format!(" {text} |")),
                None => md.push_str(" – |"),
            }
        }
        md.push('\n');
    }
    md.push_str(&legend(cells.iter().map(|(c, _)| c)));
    md
}

/// What each column's policy knows and how it decides, one line per policy of `cells` (in the
/// order they first come): the expert plans on the true map (so the sonars' noise never reaches
/// it), the planners on what the sonars showed, a learned policy on its feature set, as its
/// teacher taught it.
fn legend<'a>(cells: impl Iterator<Item = &'a TableCell<'a>>) -> String {
    let mut md = String::from("\n**What each policy knows.**\n\n");
    let mut seen: Vec<&str> = Vec::new();
    for row in cells {
        if seen.contains(&row.policy) {
            continue;
        }
        seen.push(row.policy);
        let text = match row.policy {
            "expert" => "A\\* on the true map: it knows every obstacle from the start and reads no \
                         sonar, so noise cannot mislead it (why it holds 100 % at every σ); the reference, \
                         not a competitor"
                .to_string(),
            "belief" => "A\\* replanning on a log-odds belief map built from the sonars' echoes, which \
                         weighs each noisy reading"
                .to_string(),
            "replan" => "A\\* replanning on the map the sonars have shown (each echo taken as true), \
                         unknown cells free"
                .to_string(),
            "bug2" => "Bug2 on the sonars and the goal's direction, no map".to_string(),
            learned => {
                let how = match learned.rsplit(' ').next() {
                    Some("bc") => "behaviour cloning of its teacher's demonstrations",
                    Some("dagger") => "DAgger: trained on the states it visits, labelled by its teacher",
                    Some("distilled") => "one decision tree distilled from the DAgger policy",
                    _ => "a learned policy",
                };
                let features = row.features.map_or("its".to_string(), |f| format!("the {f}"));
                let teacher = row.teacher.map_or(String::new(), |t| format!(", teacher {t}"));
                let noise =
                    row.trained_noise.map_or("clean sonars".to_string(), |n| format!("sonar noise {n}"));
                format!("{how}; reads {features} feature set, trained under {noise}{teacher}")
            }
        };
        md.push_str(&format!("- **{}**: {text}.\n", row.policy));
    }
    md
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn the_training_noise_of_a_model_folder_is_read_for_its_rows() {
        use crate::prelude::*;
        let dir = tempfile::tempdir().unwrap();
        let data = Dataset::new(vec![1.0; 22], 11, vec![0, 3], 8).unwrap();
        let model = fit_base(
            LearnerKind::RandomForest,
            &data,
            &HyperParams::parse(&["n_estimators=1".into()]).unwrap(),
            0,
        )
        .unwrap();
        let needs = crate::model_needs::ModelNeeds::new(&SonarConfig::default(), FeatureSet::Paper);
        let (noisy, clean) = (dir.path().join("noisy"), dir.path().join("clean"));
        for (folder, noise) in [(&noisy, SonarNoise::INDOOR), (&clean, SonarNoise::CLEAN)] {
            std::fs::create_dir(folder).unwrap();
            for file in ["bc.json", "model.json"] {
                crate::model_file::save_policy_model(&model, &needs.trained_under(noise), &folder.join(file))
                    .unwrap();
            }
        }
        let entries = [format!("N={}", noisy.display()), format!("C={}", clean.display())];
        let (learned, _) = load_folders(&entries).unwrap();
        let noise: Vec<(&str, Option<SonarNoise>)> =
            learned.iter().map(|l| (l.name.as_str(), l.noise)).collect();
        assert_eq!(
            noise,
            [
                ("N bc", Some(SonarNoise::INDOOR)),
                ("N dagger", Some(SonarNoise::INDOOR)),
                ("C bc", None),
                ("C dagger", None)
            ]
        );
    }

    #[test]
    fn bad_settings_are_refused_naming_them() {
        let bad = |p: RegimesProtocol| check(&p).unwrap_err().to_string();
        assert!(bad(RegimesProtocol { sizes: vec![8], ..Default::default() }).starts_with("sizes "));
        assert!(bad(RegimesProtocol { sigmas: vec![2.0], ..Default::default() }).starts_with("sigmas "));
        assert!(
            bad(RegimesProtocol { maps_per_family: 0, ..Default::default() }).starts_with("maps_per_family ")
        );
        let e = load_folders(&["nodir".into()]).err().unwrap().to_string();
        assert!(e.starts_with("models `nodir`: give NAME=DIR"), "{e}");
        let e = load_folders(&["a=/no/such/folder".into()]).err().unwrap().to_string();
        assert!(e.contains("/no/such/folder/bc.json"), "{e}");
    }

    #[test]
    fn the_planners_fill_a_small_table_and_the_markdown_lays_it_out() {
        let p = RegimesProtocol {
            sizes: vec![32],
            sigmas: vec![0.0],
            maps_per_family: 1,
            routes_per_map: 1,
            queries_per_map: 1,
            ..Default::default()
        };
        let r = regimes(&p, &crate::experiments::NoProgress).unwrap();
        let families: Vec<&str> = r.rows.iter().map(|r| r.family.as_str()).collect();
        assert_eq!(families.iter().filter(|f| **f == "validation").count(), 4);
        assert!(families.contains(&"narrow") && families.contains(&"paper"));
        let expert = r.rows.iter().find(|r| r.family == "paper" && r.policy == "expert").unwrap();
        assert_eq!((expert.size, expert.tr, expert.episodes), (32, 100.0, 6));
        let replan_val = r.rows.iter().find(|r| r.family == "validation" && r.policy == "replan").unwrap();
        assert_eq!(replan_val.tr, 100.0);
        let belief_val = r.rows.iter().find(|r| r.family == "validation" && r.policy == "belief").unwrap();
        assert_eq!(belief_val.tr, 100.0, "noise-free the belief replanner is the replanner");
        let md = regimes_md(&r, "lfdnav regimes");
        assert!(md.contains("| family | size | σ | episodes | expert | belief | replan | bug2 |"), "{md}");
        assert!(md.contains("| paper | 32 | 0 | 6 | 100.0 / "), "{md}");
        assert!(md.contains("- **expert**: A\\* on the true map") && md.contains("- **bug2**: "), "{md}");
        assert_eq!(regimes_csv(&r.rows).lines().count(), r.rows.len() + 1);
    }
    /// The committed `regimes.md` tables under `docs/` (a run's folder, or a seed's folder of a
    /// run over seeds) are what [`regimes_md`] writes from the `regimes.json` beside them
    /// (`LFDNAV_UPDATE_DOCS=1` rewrites them after a change of format).
    #[test]
    fn the_committed_tables_are_what_their_json_gives() {
        let docs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
        let tables = committed_runs(&docs, "regimes.json");
        assert!(tables.len() >= 2, "{tables:?}");
        for dir in tables {
            let report: RegimesReport =
                serde_json::from_str(&std::fs::read_to_string(dir.join("regimes.json")).unwrap()).unwrap();
            let old = std::fs::read_to_string(dir.join("regimes.md")).unwrap();
            let command =
                old.split_once("Written by `").and_then(|(_, r)| r.split_once("` (lfdnav")).unwrap().0;
            let md = regimes_md(&report, command);
            if std::env::var_os("LFDNAV_UPDATE_DOCS").is_some() {
                std::fs::write(dir.join("regimes.md"), &md).unwrap();
            } else {
                assert_eq!(md, old, "{}: run with LFDNAV_UPDATE_DOCS=1", dir.display());
            }
            assert!(md.contains("- **expert**: A\\* on the true map"), "{md}");
        }
    }

    /// The folders under `docs` (two levels deep) that hold a file `name`, sorted.
    pub(crate) fn committed_runs(docs: &std::path::Path, name: &str) -> Vec<std::path::PathBuf> {
        let mut out = Vec::new();
        let subdirs = |d: &std::path::Path| -> Vec<std::path::PathBuf> {
            std::fs::read_dir(d)
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.is_dir())
                .collect()
        };
        for dir in subdirs(docs) {
            for d in std::iter::once(dir.clone()).chain(subdirs(&dir)) {
                if d.join(name).is_file() && d.join(name.replace(".json", ".md")).is_file() {
                    out.push(d);
                }
            }
        }
        out.sort();
        out
    }
}
