//! Rollouts: every route of a set of maps driven by the β mixture (the `mixture` module), the
//! visited states labelled by the teacher, in parallel and seeded per route.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::mixture::Mixture;
use super::record::RowOrigin;
use crate::demos::{DemoRow, DemoSource};
use crate::episode::{derive_seed, run_episode, EpisodeConfig, Outcome, Policy};
use crate::error::{Error, Result};
use crate::robot::Pose;
use crate::teacher::Teacher;

/// The labelled states of [`rollouts`]: rows (in source, route, step order) and, for each, where
/// it came from (the `round` field is left 0 for the caller to set), and how the episodes ended.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rollouts {
    /// The visited states with the teacher's labels.
    pub rows: Vec<DemoRow>,
    /// `origins[k]` describes `rows[k]`.
    pub origins: Vec<RowOrigin>,
    /// One outcome per route.
    pub outcomes: Vec<Outcome>,
}

/// Drives every route of `sources` with the mixture of `learner` (none = the teacher alone) and
/// `teacher`, which executes its action with probability `beta` at each step (a coin seeded by
/// `seed` and the route's index) and labels every visited state, having seen every step of the
/// episode ([`crate::teacher::Labeller`]); returns the labelled states and how the episodes
/// ended. The result is the same for any number of rayon threads.
///
/// Errors when a route's goal is unreachable from its start or the episode runner fails.
pub fn rollouts<'p>(
    sources: &[DemoSource<'_>],
    learner: Option<&(dyn Fn() -> Box<dyn Policy + 'p> + Sync)>,
    beta: f64,
    teacher: Teacher,
    episode: &EpisodeConfig,
    seed: u64,
) -> Result<Rollouts> {
    let jobs: Vec<(usize, usize)> =
        sources.iter().enumerate().flat_map(|(s, src)| (0..src.routes.len()).map(move |r| (s, r))).collect();
    type PerRoute = (Vec<DemoRow>, Vec<Pose>, Outcome);
    let per_route: Vec<PerRoute> = jobs
        .par_iter()
        .enumerate()
        .map(|(j, &(s, r))| {
            let src = &sources[s];
            let route = &src.routes[r];
            let goal = src.world.goal(route.goal)?;
            if goal.field.steps(route.start).is_none() {
                return Err(Error::Invalid(format!(
                    "map {} route {r}: goal ({}, {}) unreachable from ({}, {})",
                    src.map, route.goal.x, route.goal.y, route.start.x, route.start.y
                )));
            }
            let job_seed = derive_seed(seed, j as u64);
            let mut mixture = Mixture::new(
                learner.map(|f| f()),
                teacher.labeller_under(episode.sonar_noise_in(src.world)?)?,
                beta,
                ChaCha8Rng::seed_from_u64(job_seed),
                src.map.to_string(),
                r,
            );
            let result =
                run_episode(src.world, route, &mut mixture, episode, derive_seed(episode.seed, job_seed))?;
            Ok((mixture.rows, mixture.poses, result.outcome))
        })
        .collect::<Result<_>>()?;
    let mut out = Rollouts::default();
    for (rows, poses, outcome) in per_route {
        out.rows.extend(rows);
        out.origins.extend(poses.into_iter().map(|pose| RowOrigin { round: 0, pose }));
        out.outcomes.push(outcome);
    }
    Ok(out)
}
