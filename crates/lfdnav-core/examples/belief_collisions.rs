//! Where the belief replanner collides under a noise model: for each collision on the validation
//! set, the step it took and what the belief held of the cells it stepped into.
//!
//! ```text
//! cargo run --release -p lfdnav-core --example belief_collisions -- indoor
//! ```

use lfdnav_core::baseline::{BeliefReplanPolicy, BeliefSettings};
use lfdnav_core::episode::{Driver, Episode, EpisodeConfig, Outcome, Policy};
use lfdnav_core::grid::step_footprint;
use lfdnav_core::paper_maps::{validation_set, ShippedConfig, SHIPPED_SEED};
use lfdnav_core::{SonarConfig, SonarNoise, World};

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("belief_collisions: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let noise: SonarNoise = std::env::args().nth(1).unwrap_or_else(|| "indoor".into()).parse()?;
    let set = validation_set(SHIPPED_SEED, &ShippedConfig::default())?;
    let config = EpisodeConfig { sonar_noise: noise, ..EpisodeConfig::default() };
    for (i, r) in set.routes().iter().enumerate() {
        let world = World::new((*set.maps()[r.map].grid).clone(), SonarConfig::default())?;
        let mut policy = BeliefReplanPolicy::on(BeliefSettings::tuned(noise)?);
        let mut ep = Episode::new(&world, &r.route, &config, i as u64, Driver::of(&policy))?;
        policy.reset(&r.route);
        while !ep.is_done() {
            let ctx = ep.context();
            let (pose, sonars) = (ctx.pose, ctx.observation.sonars().to_vec());
            let action = policy.act(&ctx);
            let report = ep.step(action)?;
            if report.outcome == Some(Outcome::Collision) {
                let heading = pose.heading.turned(action.heading_offset());
                let (dx, dy) = heading.offset();
                let map = policy.sensed().ok_or("the replanner has no map after a step")?;
                let cells: Vec<_> = step_footprint(pose.cell, dx, dy)
                    .map(|c| (c, world.grid().is_blocked(c), map.log_odds(c)))
                    .collect();
                let k = action.heading_offset().rem_euclid(8) as usize;
                println!("route {i} step {}: {action:?} from {pose:?}; reading {:.2}; footprint (cell, blocked, log-odds) {cells:?}", ep.steps(), sonars[k]);
            }
        }
    }
    Ok(())
}
