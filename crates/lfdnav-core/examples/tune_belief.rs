//! Chooses the belief replanner's log-odds parameters for a sonar noise model on the selection
//! maps (generated paper-style maps, never the validation set), and reports the choice on the
//! validation set beside the replanner on the sensed map:
//!
//! ```text
//! cargo run --release -p lfdnav-core --example tune_belief -- harsh [SEEDS]
//! cargo run --release -p lfdnav-core --example tune_belief -- hit_sigma=0.05 2 --tuned
//! ```
//!
//! With `--tuned` it only scores the parameters `BeliefParams::tuned` gives the model.
//!
//! The grid searched and the rule are below: the grid's best is the highest mean TR over the
//! seeds on the selection maps (ties to the shorter TP, then to the earlier grid point), and it
//! replaces the set `BeliefParams::tuned` gives the model only when it beats that set by more than
//! one episode of the selection runs. `docs/belief-replanner.md` records the runs and
//! `BeliefParams::tuned` the values chosen.

use lfdnav_core::baseline::{BeliefParams, BeliefReplanPolicy, BeliefSettings, ReplanPolicy};
use lfdnav_core::episode::{evaluate, EpisodeConfig, EpisodeJob, Summary};
use lfdnav_core::paper_maps::{
    paper_style_set, validation_set, ShippedConfig, SELECTION_STREAM, SHIPPED_SEED,
};
use lfdnav_core::{MapSet, SonarConfig, SonarNoise, World};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn worlds(set: &MapSet) -> Res<Vec<World>> {
    Ok(set
        .maps()
        .iter()
        .map(|m| World::new((*m.grid).clone(), SonarConfig::default()))
        .collect::<Result<_, _>>()?)
}

fn jobs<'a>(set: &MapSet, worlds: &'a [World]) -> Vec<EpisodeJob<'a>> {
    set.routes().iter().map(|r| EpisodeJob { world: &worlds[r.map], route: r.route }).collect()
}

/// Mean TR and TP over `seeds` runs of `jobs` under `noise`, and the episodes that ended in a
/// collision and at the step limit.
fn score(
    jobs: &[EpisodeJob<'_>],
    noise: SonarNoise,
    seeds: u64,
    planner: BeliefOrReplan,
) -> Res<(f64, f64, usize, usize)> {
    let (mut tr, mut tp, mut collisions, mut limits) = (0.0, 0.0, 0, 0);
    for seed in 0..seeds {
        let config = EpisodeConfig { sonar_noise: noise, seed, ..EpisodeConfig::default() };
        let results = match planner {
            BeliefOrReplan::Belief(s) => evaluate(jobs, |_| BeliefReplanPolicy::on(s), &config),
            BeliefOrReplan::Replan => evaluate(jobs, |_| ReplanPolicy::new(), &config),
        }?;
        let s = Summary::from_results(&results);
        tr += s.tr;
        tp += s.tp.unwrap_or(0.0);
        collisions += s.collisions;
        limits += s.step_limits + s.loops;
    }
    Ok((tr / seeds as f64, tp / seeds as f64, collisions, limits))
}

#[derive(Clone, Copy)]
enum BeliefOrReplan {
    Belief(BeliefSettings),
    Replan,
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tune_belief: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Res<()> {
    let mut args = std::env::args().skip(1);
    let noise: SonarNoise = args.next().unwrap_or_else(|| "harsh".into()).parse()?;
    let seeds: u64 = match args.next() {
        None => 3,
        Some(s) => s.parse().map_err(|e| format!("SEEDS `{s}`: {e}"))?,
    };
    let selection = paper_style_set(SHIPPED_SEED, SELECTION_STREAM, 20, "sel", &ShippedConfig::default())?;
    let validation = validation_set(SHIPPED_SEED, &ShippedConfig::default())?;
    let (sel_worlds, val_worlds) = (worlds(&selection)?, worlds(&validation)?);
    let (sel, val) = (jobs(&selection, &sel_worlds), jobs(&validation, &val_worlds));

    if args.next().as_deref() == Some("--tuned") {
        // Only the parameters `BeliefParams::tuned` gives this model, on both sets.
        let settings = BeliefSettings::tuned(noise)?;
        for (name, jobs) in [("selection", &sel), ("validation", &val)] {
            let belief = score(jobs, noise, seeds, BeliefOrReplan::Belief(settings))?;
            let replan = score(jobs, noise, seeds, BeliefOrReplan::Replan)?;
            println!("{name} ({noise}): belief (TR, TP, collisions, limits) {belief:?}; replan {replan:?}");
        }
        return Ok(());
    }
    let mut best: Option<(f64, f64, BeliefParams)> = None;
    let occupied_step = 0.4f32;
    for guard in [1.0f32, 1.5] {
        for free_ratio in [1.0f32, 2.0, 4.0] {
            for clamp_ratio in [2.0f32, 4.0, 8.0] {
                for free_margin in [1.5f32, 3.0] {
                    for hit_width in [2.0f32, 3.0] {
                        for max_ratio in [0.0f32, 0.25, 0.5, 1.0] {
                            // Free evidence that must outweigh the occupied: only where max-range
                            // readings give some (two of them, not one, then free a cell).
                            let free_ats: &[f32] = if max_ratio > 0.0 { &[0.0, 1.5] } else { &[0.0] };
                            for &free_at_ratio in free_ats {
                                let params = BeliefParams {
                                    free_step: occupied_step * free_ratio,
                                    max_free_step: occupied_step * max_ratio,
                                    occupied_step,
                                    blocked_at: occupied_step,
                                    free_at: occupied_step * max_ratio * free_at_ratio,
                                    clamp: occupied_step * clamp_ratio,
                                    free_margin,
                                    hit_width,
                                    guard,
                                };
                                let (tr, tp, c, l) = score(
                                    &sel,
                                    noise,
                                    seeds,
                                    BeliefOrReplan::Belief(BeliefSettings::new(noise, params)?),
                                )?;
                                println!(
                            "guard {guard} free×{free_ratio} clamp×{clamp_ratio} margin {free_margin} width {hit_width} max×{max_ratio} free_at×{free_at_ratio}: TR {tr:.2} TP {tp:.2} collisions {c} limits {l}"
                        );
                                if best.is_none_or(|(btr, btp, _)| tr > btr || tr == btr && tp < btp) {
                                    best = Some((tr, tp, params));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let (tr, tp, best) = best.ok_or("the grid is empty")?;
    println!("the grid's best on selection (TR {tr:.2}, TP {tp:.2}): {best:?}");
    // The set in use stays unless the grid's best beats it by more than one episode of these
    // runs: a tie, or one episode more, is within what a reseeded run moves.
    let in_use = BeliefParams::tuned(&noise);
    let (in_use_tr, in_use_tp, _, _) =
        score(&sel, noise, seeds, BeliefOrReplan::Belief(BeliefSettings::new(noise, in_use)?))?;
    println!("in use (BeliefParams::tuned) on selection (TR {in_use_tr:.2}, TP {in_use_tp:.2}): {in_use:?}");
    let one_episode = 100.0 / (sel.len() as f64 * seeds as f64);
    let params = if tr > in_use_tr + one_episode + 1e-9 {
        println!(
            "chosen: the grid's best (more than one episode, {one_episode:.2} points, above the set in use)"
        );
        best
    } else {
        println!("chosen: the set in use (the grid's best is within one episode, {one_episode:.2} points)");
        in_use
    };
    let belief = score(&val, noise, seeds, BeliefOrReplan::Belief(BeliefSettings::new(noise, params)?))?;
    let replan = score(&val, noise, seeds, BeliefOrReplan::Replan)?;
    println!("selection: replan {:?}", score(&sel, noise, seeds, BeliefOrReplan::Replan)?);
    println!("validation ({noise}): belief (TR, TP, collisions, limits) {belief:?}; replan {replan:?}");
    Ok(())
}
