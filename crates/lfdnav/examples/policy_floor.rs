//! A learned policy's step against the step floor, both timed in one process (the ratio that
//! `scripts/bench_guard.py` guards, `docs/benchmarks.md` §8).
//!
//! A random forest (the default hyper-parameters: 100 full trees) is fitted on the expert's
//! demonstrations of the shipped training maps with the `full` feature set (every `--every`-th
//! row), then drives the 80 validation episodes once, recording its actions. Each repetition
//! then times, on this thread, alternately:
//!
//! - the **policy**: the same episodes driven by the forest (the step, the set's row, the
//!   prediction);
//! - the **floor**: the same episodes replayed from the recorded actions, with the same memory
//!   needs and the set's row filled at every step, but no prediction.
//!
//! It prints one line per repetition and last a JSON object with the medians (µs per step and
//! the ratio floor / policy: higher is cheaper prediction). The replay must take the very same
//! steps (no noise, no slip), which it asserts.
//!
//! `cargo run --release -p lfdnav --example policy_floor -- [--reps N] [--every K] [--features SET]`

use std::hint::black_box;
use std::time::Instant;

use lfdnav::core::episode::{derive_seed, Episode, EpisodeJob};
use lfdnav::core::memory::MAX_FEATURES;
use lfdnav::core::policy::{Driver, Policy};
use lfdnav::policy::classifier_policy_on;
use lfdnav::prelude::*;

/// Seconds each of the two timed parts takes at least in one repetition.
const PART_SECONDS: f64 = 0.15;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Restarts every episode on its job with the seed [`lfdnav::core::episode::evaluate`] gives it.
fn restart<'w>(
    episodes: &mut [Episode<&'w World>],
    jobs: &[EpisodeJob<'w>],
    config: &EpisodeConfig,
    driver: Driver,
) -> Res<()> {
    for (i, (ep, job)) in episodes.iter_mut().zip(jobs).enumerate() {
        ep.restart(job.world, &job.route, config, derive_seed(config.seed, i as u64), driver)?;
    }
    Ok(())
}

/// Seconds to drive every episode by `policy`.
fn run_policy<'w>(
    episodes: &mut [Episode<&'w World>],
    jobs: &[EpisodeJob<'w>],
    config: &EpisodeConfig,
    driver: Driver,
    policy: &mut impl Policy,
) -> Res<f64> {
    restart(episodes, jobs, config, driver)?;
    let t0 = Instant::now();
    for (ep, job) in episodes.iter_mut().zip(jobs) {
        policy.reset(&job.route);
        while !ep.is_done() {
            let a = policy.act(&ep.context());
            black_box(ep.step(a)?);
        }
    }
    Ok(t0.elapsed().as_secs_f64())
}

/// Seconds to replay every episode from its recorded `actions`, filling the row of `features`
/// at every step as the policy does, without predicting.
fn run_floor<'w>(
    episodes: &mut [Episode<&'w World>],
    jobs: &[EpisodeJob<'w>],
    actions: &[Vec<Action>],
    config: &EpisodeConfig,
    driver: Driver,
    features: FeatureSet,
) -> Res<f64> {
    restart(episodes, jobs, config, driver)?;
    let mut buf = [0.0f32; MAX_FEATURES];
    let t0 = Instant::now();
    for (ep, taken) in episodes.iter_mut().zip(actions) {
        for &a in taken {
            black_box(features.fill(ep.observation(), ep.memory(), &mut buf)[0]);
            black_box(ep.step(black_box(a))?);
        }
        assert!(ep.is_done(), "the replay took the policy's steps");
    }
    Ok(t0.elapsed().as_secs_f64())
}

fn main() -> Res<()> {
    let mut reps = 5usize;
    let mut every = 8usize;
    let mut features = FeatureSet::Full;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--reps" => reps = value()?.parse()?,
            "--every" => every = value()?.parse()?,
            "--features" => features = value()?.parse()?,
            _ => return Err(format!("unknown argument {a}").into()),
        }
    }
    if reps == 0 || every == 0 {
        return Err("--reps and --every must be at least 1".into());
    }

    let sonar = SonarConfig::default();
    let train = LoadedSet::shipped(ShippedSet::Train, sonar)?;
    let validation = LoadedSet::shipped(ShippedSet::Validation, sonar)?;
    let all = train.demonstrations(&DemoOptions::default())?.dataset(features)?;
    let rows: Vec<usize> = (0..all.n_rows()).step_by(every).collect();
    let data = all.select(&rows);
    let t0 = Instant::now();
    let forest = fit_base(LearnerKind::RandomForest, &data, &HyperParams::default(), 0)?;
    eprintln!(
        "forest fitted on {} rows of {} features in {:.2} s",
        data.n_rows(),
        data.n_features(),
        t0.elapsed().as_secs_f64()
    );

    let config = EpisodeConfig::default();
    let jobs = validation.jobs();
    let mut policy = classifier_policy_on(&forest, features)?;
    let driver = Driver::of(&policy);

    // The policy's episodes once, their actions recorded.
    let mut episodes = Vec::with_capacity(jobs.len());
    let mut actions: Vec<Vec<Action>> = Vec::with_capacity(jobs.len());
    for (i, job) in jobs.iter().enumerate() {
        let mut ep =
            Episode::new(job.world, &job.route, &config, derive_seed(config.seed, i as u64), driver)?;
        policy.reset(&job.route);
        let mut taken = Vec::new();
        while !ep.is_done() {
            let a = policy.act(&ep.context());
            ep.step(a)?;
            taken.push(a);
        }
        actions.push(taken);
        episodes.push(ep);
    }
    let steps: usize = actions.iter().map(Vec::len).sum();

    // Passes per part, so that each part lasts about PART_SECONDS.
    let one = run_policy(&mut episodes, &jobs, &config, driver, &mut policy)?;
    let passes = ((PART_SECONDS / one.max(1e-6)).ceil() as usize).max(1);
    let floor_one = run_floor(&mut episodes, &jobs, &actions, &config, driver, features)?;
    let floor_passes = ((PART_SECONDS / floor_one.max(1e-6)).ceil() as usize).max(1);

    let (mut policy_us, mut floor_us, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for rep in 0..reps {
        let mut p = 0.0;
        for _ in 0..passes {
            p += run_policy(&mut episodes, &jobs, &config, driver, &mut policy)?;
        }
        let mut f = 0.0;
        for _ in 0..floor_passes {
            f += run_floor(&mut episodes, &jobs, &actions, &config, driver, features)?;
        }
        let p = p * 1e6 / (passes * steps) as f64;
        let f = f * 1e6 / (floor_passes * steps) as f64;
        eprintln!("rep {rep}: policy {p:.3} µs/step, floor {f:.3} µs/step, floor/policy {:.4}", f / p);
        policy_us.push(p);
        floor_us.push(f);
        ratios.push(f / p);
    }
    println!(
        "{{\"features\": \"{features}\", \"episodes\": {}, \"steps\": {steps}, \"train_rows\": {}, \
         \"policy_us\": {:.4}, \"floor_us\": {:.4}, \"floor_over_policy\": {:.5}}}",
        jobs.len(),
        data.n_rows(),
        median(policy_us),
        median(floor_us),
        median(ratios)
    );
    Ok(())
}
