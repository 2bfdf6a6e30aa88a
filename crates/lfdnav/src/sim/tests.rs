//! Tests of the vector environments and lock-step driving against the one-episode runners.

use crate::loaded::LoadedSet;
use crate::shipped::ShippedSet;
use crate::sim::lockstep::{drive_lockstep, EachEpisode};
use crate::sim::reward::step_with_reward;
use crate::sim::{Autoreset, RouteStream, SharedWorld, VecEpisodes};
use lfdnav_core::episode::{
    evaluate, run_episode, Driver, Episode, EpisodeConfig, ExpertPolicy, Outcome, StepLimit,
};
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::policy::FeaturePolicy;
use lfdnav_core::{Action, SonarConfig};

fn validation() -> LoadedSet {
    LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap()
}

/// A deterministic policy of the features alone that often fails: towards the longest sonar
/// reading, else the goal region's direction.
fn greedy(row: &[f32]) -> Action {
    let (best, range) =
        row[..8].iter().enumerate().fold((0, 0.0f32), |b, (i, &r)| if r > b.1 { (i, r) } else { b });
    let index = if range >= 10.0 { row[8] as usize % 8 } else { best };
    Action::from_index(index).unwrap()
}

/// Random-looking but reproducible actions: a hash of the step and the environment.
fn scripted(step: usize, env: usize) -> Action {
    Action::ALL[(step.wrapping_mul(2654435761) ^ env.wrapping_mul(40503)) % Action::COUNT]
}

/// Steps `envs` for `steps` steps with [`scripted`] actions; returns every slot of every step.
fn trace(envs: &mut VecEpisodes, steps: usize) -> Vec<Vec<crate::sim::EnvSlot>> {
    (0..steps)
        .map(|s| {
            let actions: Vec<Action> = (0..envs.num_envs()).map(|e| scripted(s, e)).collect();
            envs.step(&actions).unwrap();
            envs.slots().to_vec()
        })
        .collect()
}

#[test]
fn an_environment_runs_the_same_episodes_whatever_the_number_of_environments_and_threads() {
    let val = validation();
    let make = |n| {
        let mut v =
            VecEpisodes::new(&val, n, EpisodeConfig::default(), FeatureSet::Memory, Autoreset::NextStep)
                .unwrap();
        v.reset(Some(11), None).unwrap();
        v
    };
    let wide = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(|| {
        let mut v = make(1100); // above twice the per-task minimum: stepped in parallel
        trace(&mut v, 120)
    });
    let narrow = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| {
        let mut v = make(3);
        trace(&mut v, 120)
    });
    let resets = wide.iter().flatten().filter(|s| s.steps == 0).count();
    assert!(resets > 100, "the scripted actions end many episodes ({resets} resets)");
    for (w, n) in wide.iter().zip(&narrow) {
        assert_eq!(&w[..3], &n[..], "environments 0..3 of 1,100 and of 3");
    }
}

#[test]
fn a_vector_of_one_runs_the_episodes_of_its_route_stream() {
    let val = validation();
    let mut v =
        VecEpisodes::new(&val, 1, EpisodeConfig::default(), FeatureSet::Paper, Autoreset::NextStep).unwrap();
    v.reset(Some(5), None).unwrap();
    let mut stream = RouteStream::new(5);
    for episode in 0..4 {
        let (route, seed) = stream.next_episode(val.n_routes());
        let r = val.set.routes()[route];
        let world = SharedWorld::new(val.worlds.clone(), r.map).unwrap();
        let mut alone =
            Episode::new(world, &r.route, &EpisodeConfig::default(), seed, Driver::deterministic()).unwrap();
        assert_eq!(v.slots()[0].route, route, "episode {episode}");
        assert_eq!(v.slots()[0].pose, alone.pose());
        let mut s = 0;
        while !alone.is_done() {
            let a = scripted(s, episode);
            let (_, reward) = step_with_reward(&mut alone, a).unwrap();
            v.step(&[a]).unwrap();
            let slot = v.slots()[0];
            assert_eq!((slot.pose, slot.reward, slot.outcome), (alone.pose(), reward, alone.outcome()));
            assert_eq!(&slot.observation[..11], &alone.observation().0[..]);
            s += 1;
        }
        // NextStep: the step after the end resets, ignores its action and reports reward 0.
        v.step(&[Action::Forward]).unwrap();
        let slot = v.slots()[0];
        assert_eq!((slot.steps, slot.reward, slot.terminated, slot.truncated), (0, 0.0, false, false));
        assert_eq!(slot.executed_action, None);
    }
}

#[test]
fn same_step_autoreset_reports_the_ended_episode_and_starts_the_next() {
    let val = validation();
    let config = EpisodeConfig { step_limit: StepLimit::Fixed(3), ..EpisodeConfig::default() };
    let mut v = VecEpisodes::new(&val, 2, config, FeatureSet::Paper, Autoreset::SameStep).unwrap();
    v.reset(Some(0), None).unwrap();
    let mut ended = 0;
    for s in 0..30 {
        let before: Vec<_> = v.slots().to_vec();
        let actions: Vec<Action> =
            before.iter().map(|b| b.expert_action.unwrap_or(Action::Forward)).collect();
        v.step(&actions).unwrap();
        for (b, a) in before.iter().zip(v.slots()) {
            match a.ended {
                Some(e) => {
                    ended += 1;
                    assert!(a.terminated || a.truncated, "step {s}");
                    assert_eq!((a.steps, a.outcome), (0, None), "the slot shows the new episode");
                    assert_eq!(e.steps, b.steps + 1);
                    assert_ne!(e.outcome, Outcome::Collision, "the expert does not collide");
                }
                None => assert_eq!(a.steps, b.steps + 1),
            }
        }
    }
    assert!(ended >= 10, "3-step limits end an episode every 3 steps ({ended})");
}

#[test]
fn disabled_autoreset_refuses_to_step_an_ended_environment_until_it_is_reset() {
    let val = validation();
    let config = EpisodeConfig { step_limit: StepLimit::Fixed(1), ..EpisodeConfig::default() };
    let mut v = VecEpisodes::new(&val, 2, config, FeatureSet::Paper, Autoreset::Disabled).unwrap();
    v.reset(Some(0), None).unwrap();
    v.step(&[Action::Forward, Action::Forward]).unwrap();
    let before = v.slots().to_vec();
    assert!(before.iter().all(|s| s.outcome.is_some()));
    let e = v.step(&[Action::Forward, Action::Forward]).unwrap_err();
    assert!(e.to_string().contains("environment 0 has ended"), "{e}");
    assert_eq!(v.slots(), &before[..], "nothing moved");
    v.reset(None, Some(&[true, false])).unwrap();
    assert_eq!((v.slots()[0].steps, v.slots()[0].outcome), (0, None));
    assert_eq!(v.slots()[1], before[1]);
    assert!(v.step(&[Action::Forward]).is_err(), "one action for two environments");
    assert!(v.reset(None, Some(&[true])).is_err(), "a mask of the wrong length");
}

#[test]
fn lockstep_equals_one_episode_at_a_time_and_records_the_imitation_layout() {
    let val = validation();
    let config = EpisodeConfig { seed: 9, ..EpisodeConfig::default() };
    let policy = || FeaturePolicy::new(FeatureSet::Paper, greedy);
    let alone = evaluate(&val.jobs(), |_| policy(), &config).unwrap();
    let mut calls = 0;
    struct Counting<'c, P>(EachEpisode<P>, &'c mut usize);
    impl<P: lfdnav_core::episode::Policy> crate::sim::BatchPolicy for Counting<'_, P> {
        fn act_batch(&mut self, b: &crate::sim::Batch<'_>, out: &mut Vec<Action>) -> crate::Result<()> {
            *self.1 += 1;
            self.0.act_batch(b, out)
        }
    }
    let (together, rollouts) = drive_lockstep(
        &val.jobs(),
        &config,
        FeatureSet::Paper,
        &mut Counting(EachEpisode(policy()), &mut calls),
        true,
    )
    .unwrap();
    assert!(together.iter().zip(&alone).all(|(a, b)| a.same_run(b)));
    // A collision is an action taken without a step counted.
    let actions_taken =
        |r: &lfdnav_core::episode::EpisodeResult| r.steps + usize::from(r.outcome == Outcome::Collision);
    let longest = alone.iter().map(actions_taken).max().unwrap();
    assert_eq!(calls, longest, "one call per action of the longest episode");
    assert!(alone.iter().any(|r| r.outcome != Outcome::Success), "the greedy policy fails somewhere");
    for (r, res) in rollouts.unwrap().iter().zip(&alone) {
        assert_eq!(r.actions.len(), actions_taken(res));
        assert_eq!(r.observations.len(), (r.actions.len() + 1) * 11);
        assert_eq!((r.expert_actions.len(), r.rewards.len()), (r.actions.len(), r.actions.len()));
        assert_eq!(r.poses.len(), r.actions.len() + 1);
        assert_eq!(r.terminal(), matches!(res.outcome, Outcome::Success | Outcome::Collision));
        for (k, a) in r.actions.iter().enumerate() {
            assert_eq!(
                *a,
                greedy(&r.observations[k * 11..(k + 1) * 11]),
                "the recorded rows are the policy's input"
            );
        }
    }
    // The expert through lock-step equals its own episodes.
    let r = run_episode(
        val.jobs()[0].world,
        &val.jobs()[0].route,
        &mut ExpertPolicy,
        &config,
        lfdnav_core::episode::derive_seed(9, 0),
    )
    .unwrap();
    let (e, _) =
        drive_lockstep(&val.jobs()[..1], &config, FeatureSet::Paper, &mut EachEpisode(ExpertPolicy), false)
            .unwrap();
    assert!(e[0].same_run(&r));
}

#[test]
fn a_policy_that_gives_the_wrong_number_of_actions_is_an_error() {
    struct Short;
    impl crate::sim::BatchPolicy for Short {
        fn act_batch(&mut self, b: &crate::sim::Batch<'_>, out: &mut Vec<Action>) -> crate::Result<()> {
            out.extend(std::iter::repeat_n(Action::Forward, b.len() - 1));
            Ok(())
        }
    }
    let val = validation();
    let e = drive_lockstep(&val.jobs(), &EpisodeConfig::default(), FeatureSet::Paper, &mut Short, false)
        .unwrap_err();
    assert!(e.to_string().contains("79 actions for 80 running episodes"), "{e}");
}
