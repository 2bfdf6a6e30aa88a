//! Optional memory features beyond the paper's 11: the previous action and a visit count of the
//! current cell. **Off by default**; the paper's feature set is [`FeatureSet::Paper`].
//!
//! A memoryless policy on `d1..d8, gr, dg, dr` cannot tell the first pass through a junction
//! from the fifth, so in dead ends and mazes it re-enters the same cycle. [`FeatureSet::Memory`]
//! appends two numbers that let it tell them apart:
//!
//! * **`prev`**: the index 0..7 of the action the driving policy chose at the previous step
//!   (the commanded action — with actuation slip the executed one may differ, and the robot does
//!   not know that), [`NO_PREVIOUS_ACTION`] = 8 at the first step;
//! * **`visits`**: how many times the robot was in the current cell before (0 on the first
//!   visit; the start cell counts as visited once at step 0).
//!
//! Every [`crate::Episode`] (the step rule of every episode) owns one [`MemoryTracker`] and
//! hands its [`MemoryState`] to the policy in [`crate::StepContext::memory`], so every policy —
//! the expert, a learner, DAgger's learner/expert mixture — sees the same, true history of the
//! episode; the demonstrations ([`crate::DemoRow::memory`]) record it for every row, so any
//! feature set can be chosen at training time.
//!
//! A policy whose action depends on [`MemoryState`] is not a function of (cell, heading): the
//! runner's loop detection (same (cell, heading) twice ⇒ the cycle repeats forever) does not
//! apply to it, and [`FeaturePolicy`] reports [`Policy::is_deterministic`]` == false` for the
//! memory set. A cycling memory policy therefore runs until the step limit and is counted as
//! [`crate::Outcome::StepLimit`], never hidden.

use crate::episode::{Policy, StepContext};
use crate::error::{Error, Result};
use crate::grid::Cell;
use crate::observe::{Observation, FEATURE_NAMES};
use crate::robot::Action;

/// The value of `prev` at an episode's first step (no previous action): [`Action::COUNT`], one
/// past the last action index.
pub const NO_PREVIOUS_ACTION: f32 = Action::COUNT as f32;

/// Names of the memory set's 13 features, in row order (also the CSV column names).
pub const MEMORY_FEATURE_NAMES: [&str; 13] =
    ["d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr", "prev", "visits"];

/// The most features any [`FeatureSet`] has.
pub const MAX_FEATURES: usize = MEMORY_FEATURE_NAMES.len();

/// Which numbers a policy sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureSet {
    /// The paper's 11: `d1..d8, gr, dg, dr` (the default).
    #[default]
    Paper,
    /// The paper's 11, then `prev` and `visits` ([`MemoryState`]): 13.
    Memory,
}

impl FeatureSet {
    /// Both sets, paper first.
    pub const ALL: [FeatureSet; 2] = [FeatureSet::Paper, FeatureSet::Memory];

    /// The column names, in row order.
    ///
    /// ```
    /// use lfdnav_core::memory::FeatureSet;
    /// assert_eq!(FeatureSet::Paper.names().last(), Some(&"dr"));
    /// assert_eq!(&FeatureSet::Memory.names()[11..], &["prev", "visits"]);
    /// ```
    pub fn names(self) -> &'static [&'static str] {
        match self {
            FeatureSet::Paper => &FEATURE_NAMES,
            FeatureSet::Memory => &MEMORY_FEATURE_NAMES,
        }
    }

    /// The number of features (11 or 13).
    pub fn len(self) -> usize {
        self.names().len()
    }

    /// Always `false` (every set has features); for clippy's `len_without_is_empty`.
    pub fn is_empty(self) -> bool {
        false
    }

    /// The set whose rows have `n` features, if any (how a model file's set is recognised).
    ///
    /// ```
    /// use lfdnav_core::memory::FeatureSet;
    /// assert_eq!(FeatureSet::from_len(11), Some(FeatureSet::Paper));
    /// assert_eq!(FeatureSet::from_len(13), Some(FeatureSet::Memory));
    /// assert_eq!(FeatureSet::from_len(12), None);
    /// ```
    pub fn from_len(n: usize) -> Option<FeatureSet> {
        FeatureSet::ALL.into_iter().find(|s| s.len() == n)
    }

    /// The set's name: `paper` or `memory`.
    pub fn name(self) -> &'static str {
        match self {
            FeatureSet::Paper => "paper",
            FeatureSet::Memory => "memory",
        }
    }

    /// Writes the row of `observation` and `memory` into the front of `out` and returns it
    /// (`len()` numbers).
    ///
    /// ```
    /// use lfdnav_core::memory::{FeatureSet, MemoryState, MAX_FEATURES};
    /// use lfdnav_core::{Action, Observation};
    /// let obs = Observation([1.0; 11]);
    /// let mem = MemoryState { prev: Some(Action::Left90), visits: 2 };
    /// let mut buf = [0.0; MAX_FEATURES];
    /// assert_eq!(FeatureSet::Paper.fill(&obs, mem, &mut buf), &[1.0; 11]);
    /// let row = FeatureSet::Memory.fill(&obs, mem, &mut buf);
    /// assert_eq!(&row[11..], &[3.0, 2.0]);
    /// ```
    pub fn fill<'b>(
        self,
        observation: &Observation,
        memory: MemoryState,
        out: &'b mut [f32; MAX_FEATURES],
    ) -> &'b [f32] {
        out[..11].copy_from_slice(&observation.0);
        if self == FeatureSet::Memory {
            out[11..13].copy_from_slice(&memory.features());
        }
        &out[..self.len()]
    }

    /// Appends the row of 11 paper features `features` and `memory` to `out`.
    pub fn extend_row(self, features: &[f32; 11], memory: MemoryState, out: &mut Vec<f32>) {
        out.extend_from_slice(features);
        if self == FeatureSet::Memory {
            out.extend_from_slice(&memory.features());
        }
    }
}

impl std::fmt::Display for FeatureSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for FeatureSet {
    type Err = Error;

    /// Parses `paper` or `memory`.
    ///
    /// ```
    /// use lfdnav_core::memory::FeatureSet;
    /// assert_eq!("memory".parse::<FeatureSet>().unwrap(), FeatureSet::Memory);
    /// assert!("both".parse::<FeatureSet>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        FeatureSet::ALL
            .into_iter()
            .find(|f| f.name() == s.trim())
            .ok_or_else(|| Error::Invalid(format!("feature set {s:?}: expected paper or memory")))
    }
}

/// The memory of an episode at one step: the previous chosen action and the current cell's
/// earlier visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
pub struct MemoryState {
    /// The action the driving policy chose at the previous step (`None` at the first step).
    pub prev: Option<Action>,
    /// Times the robot was in the current cell before now (0 on the first visit).
    pub visits: u32,
}

impl MemoryState {
    /// `[prev, visits]` as features: `prev` is the action index 0..7, or
    /// [`NO_PREVIOUS_ACTION`] (8) at the first step.
    ///
    /// ```
    /// use lfdnav_core::memory::MemoryState;
    /// use lfdnav_core::Action;
    /// assert_eq!(MemoryState::default().features(), [8.0, 0.0]);
    /// assert_eq!(MemoryState { prev: Some(Action::Back), visits: 3 }.features(), [7.0, 3.0]);
    /// ```
    pub fn features(self) -> [f32; 2] {
        let prev = self.prev.map_or(NO_PREVIOUS_ACTION, |a| a.index() as f32);
        [prev, self.visits as f32]
    }
}

/// Tracks [`MemoryState`] over one episode on a `width`×`height` map.
///
/// Created at the start cell (which then counts as visited once); after each step,
/// [`MemoryTracker::record`] the action the policy chose and the cell the robot is in now.
///
/// ```
/// use lfdnav_core::memory::MemoryTracker;
/// use lfdnav_core::{Action, Cell};
/// let mut t = MemoryTracker::new(4, 4, Cell::new(0, 0));
/// assert_eq!((t.state().prev, t.state().visits), (None, 0));
/// t.record(Action::Forward, Cell::new(1, 0));
/// t.record(Action::Back, Cell::new(0, 0));
/// assert_eq!((t.state().prev, t.state().visits), (Some(Action::Back), 1));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemoryTracker {
    width: usize,
    height: usize,
    counts: Vec<u32>,
    state: MemoryState,
}

impl MemoryTracker {
    /// A tracker at the first step of an episode that starts in `start`.
    pub fn new(width: usize, height: usize, start: Cell) -> Self {
        let mut t =
            MemoryTracker { width, height, counts: vec![0; width * height], state: MemoryState::default() };
        t.state.visits = t.enter(start);
        t
    }

    /// Starts over at the first step of an episode on a `width`×`height` map that starts in
    /// `start`, as [`MemoryTracker::new`] would, reusing the counts: `visited` must hold every
    /// cell counted since the tracker was made or last restarted (an episode's trajectory), and
    /// only those are cleared.
    ///
    /// ```
    /// use lfdnav_core::memory::MemoryTracker;
    /// use lfdnav_core::{Action, Cell};
    /// let mut t = MemoryTracker::new(4, 4, Cell::new(0, 0));
    /// t.record(Action::Forward, Cell::new(1, 0));
    /// t.restart(4, 4, Cell::new(1, 0), [Cell::new(0, 0), Cell::new(1, 0)]);
    /// assert_eq!(t, MemoryTracker::new(4, 4, Cell::new(1, 0)));
    /// ```
    pub fn restart(
        &mut self,
        width: usize,
        height: usize,
        start: Cell,
        visited: impl IntoIterator<Item = Cell>,
    ) {
        if (width, height) == (self.width, self.height) {
            for cell in visited {
                if let Some(i) = self.index(cell) {
                    self.counts[i] = 0;
                }
            }
        } else {
            self.counts.clear();
            self.counts.resize(width * height, 0);
            (self.width, self.height) = (width, height);
        }
        self.state = MemoryState::default();
        self.state.visits = self.enter(start);
    }

    /// The row-major index of `cell`, `None` outside the map.
    fn index(&self, cell: Cell) -> Option<usize> {
        let inside =
            cell.x >= 0 && cell.y >= 0 && (cell.x as usize) < self.width && (cell.y as usize) < self.height;
        inside.then(|| cell.y as usize * self.width + cell.x as usize)
    }

    /// Counts a visit of `cell` and returns the visits before this one (0 outside the map).
    fn enter(&mut self, cell: Cell) -> u32 {
        let Some(i) = self.index(cell) else { return 0 };
        let c = &mut self.counts[i];
        let before = *c;
        *c = c.saturating_add(1);
        before
    }

    /// The memory at the current step.
    #[inline]
    pub fn state(&self) -> MemoryState {
        self.state
    }

    /// After a step: the policy chose `action`, and the robot is now in `cell`.
    pub fn record(&mut self, action: Action, cell: Cell) {
        let visits = self.enter(cell);
        self.state = MemoryState { prev: Some(action), visits };
    }
}

/// A policy that predicts from the row of a [`FeatureSet`]: `predict(row)` maps the row
/// (observation, then for [`FeatureSet::Memory`] the context's [`MemoryState`]) to an action.
///
/// It reports [`Policy::is_deterministic`] only for [`FeatureSet::Paper`]: with memory its action
/// depends on the history, so loop detection is off and a cycle ends at the step limit.
///
/// ```
/// use lfdnav_core::episode::{run_episode, EpisodeConfig, Outcome, Policy};
/// use lfdnav_core::memory::{FeaturePolicy, FeatureSet};
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(1, 1), Cell::new(8, 1));
/// // Back and forth, unless memory says the robot has been here before or went forward last.
/// let back = |row: &[f32]| {
///     if row.len() == 13 && (row[11] == 0.0 || row[12] >= 1.0) { Action::Forward } else { Action::Back }
/// };
/// let mut paper = FeaturePolicy::new(FeatureSet::Paper, back);
/// let r = run_episode(&world, &route, &mut paper, &EpisodeConfig::default(), 0).unwrap();
/// assert_eq!(r.outcome, Outcome::Loop);
/// let mut memory = FeaturePolicy::new(FeatureSet::Memory, back);
/// assert!(!memory.is_deterministic());
/// let r = run_episode(&world, &route, &mut memory, &EpisodeConfig::default(), 0).unwrap();
/// assert_eq!(r.outcome, Outcome::Success); // the visit count broke the cycle
/// assert_eq!(r.steps, 2 + 7);
/// ```
#[derive(Debug, Clone)]
pub struct FeaturePolicy<F> {
    set: FeatureSet,
    predict: F,
}

impl<F: FnMut(&[f32]) -> Action> FeaturePolicy<F> {
    /// A policy on the rows of `set`.
    pub fn new(set: FeatureSet, predict: F) -> Self {
        FeaturePolicy { set, predict }
    }

    /// The feature set it predicts from.
    pub fn features(&self) -> FeatureSet {
        self.set
    }
}

impl<F: FnMut(&[f32]) -> Action> Policy for FeaturePolicy<F> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let mut buf = [0.0; MAX_FEATURES];
        let row = self.set.fill(ctx.observation, ctx.memory, &mut buf);
        (self.predict)(row)
    }

    fn is_deterministic(&self) -> bool {
        self.set == FeatureSet::Paper
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::{run_episode, EpisodeConfig, Outcome, StepLimit};
    use crate::grid::OccupancyGrid;
    use crate::route::Route;
    use crate::sonar::SonarConfig;
    use crate::world::World;

    #[test]
    fn tracker_on_a_hand_made_episode() {
        // (action chosen, cell entered): right, right, back, back, back, forward.
        let steps = [
            (Action::Forward, Cell::new(1, 0)),
            (Action::Forward, Cell::new(2, 0)),
            (Action::Back, Cell::new(1, 0)),
            (Action::Back, Cell::new(2, 0)),
            (Action::Back, Cell::new(1, 0)),
            (Action::Left90, Cell::new(1, 1)),
            (Action::Right90, Cell::new(0, 1)),
            (Action::Right90, Cell::new(0, 0)),
        ];
        let mut t = MemoryTracker::new(3, 2, Cell::new(0, 0));
        let mut seen = vec![t.state()];
        for (a, c) in steps {
            t.record(a, c);
            seen.push(t.state());
        }
        let prev: Vec<Option<Action>> = seen.iter().map(|s| s.prev).collect();
        let visits: Vec<u32> = seen.iter().map(|s| s.visits).collect();
        let mut want_prev = vec![None];
        want_prev.extend(steps.iter().map(|s| Some(s.0)));
        assert_eq!(prev, want_prev);
        assert_eq!(visits, [0, 0, 0, 1, 1, 2, 0, 0, 1]);
        let feats: Vec<[f32; 2]> = seen.iter().map(|s| s.features()).collect();
        assert_eq!(feats[0], [8.0, 0.0]);
        assert_eq!(feats[3], [7.0, 1.0]);
        assert_eq!(feats[6], [3.0, 0.0]);
        // Outside the map counts nothing (and does not panic).
        t.record(Action::Forward, Cell::new(-1, 0));
        assert_eq!(t.state(), MemoryState { prev: Some(Action::Forward), visits: 0 });
    }

    /// Records what the runner hands the policy.
    struct Recorder(Vec<Action>, Vec<MemoryState>);
    impl Policy for Recorder {
        fn act(&mut self, ctx: &StepContext<'_>) -> Action {
            self.1.push(ctx.memory);
            self.0[ctx.step % self.0.len()]
        }
        fn is_deterministic(&self) -> bool {
            false
        }
    }

    #[test]
    fn the_runner_hands_the_true_history_to_the_policy() {
        let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
        let route = Route::new(Cell::new(1, 1), Cell::new(8, 8));
        let mut p = Recorder(vec![Action::Forward, Action::Back], vec![]);
        let cfg = EpisodeConfig { step_limit: StepLimit::Fixed(5), ..EpisodeConfig::default() };
        let r = run_episode(&world, &route, &mut p, &cfg, 0).unwrap();
        assert_eq!(r.outcome, Outcome::StepLimit);
        let visits: Vec<u32> = p.1.iter().map(|m| m.visits).collect();
        // Forward to (2, 2), back to (1, 1), forward (now facing North-West) to (0, 0), back.
        assert_eq!(visits, [0, 0, 1, 0, 2]);
        assert_eq!(p.1[0].prev, None);
        assert!(p.1[1..].iter().enumerate().all(|(i, m)| m.prev == Some(p.0[i % 2])));
    }

    /// Random actions (seeded), never loop-detected.
    struct Random(rand_chacha::ChaCha8Rng, Vec<MemoryState>, Vec<Action>);
    impl Policy for Random {
        fn act(&mut self, ctx: &StepContext<'_>) -> Action {
            use rand::Rng;
            self.1.push(ctx.memory);
            let a = Action::ALL[self.0.random_range(0..Action::COUNT)];
            self.2.push(a);
            a
        }
        fn is_deterministic(&self) -> bool {
            false
        }
    }

    #[test]
    fn memory_matches_the_trajectory_under_slip() {
        use rand::SeedableRng;
        let mut g = OccupancyGrid::new(12, 12);
        g.fill_rect(5, 2, 6, 9, true);
        let world = World::new(g, SonarConfig::default()).unwrap();
        let route = Route::new(Cell::new(1, 1), Cell::new(10, 10));
        for seed in 0..20 {
            let mut p = Random(rand_chacha::ChaCha8Rng::seed_from_u64(seed), vec![], vec![]);
            let cfg =
                EpisodeConfig { slip: 0.3, step_limit: StepLimit::Fixed(60), ..EpisodeConfig::default() };
            let r = run_episode(&world, &route, &mut p, &cfg, seed).unwrap();
            // One memory per step asked, visits = earlier occurrences of the cell in the trajectory,
            // prev = the action chosen (not the slipped one) at the step before.
            for (i, m) in p.1.iter().enumerate() {
                let cell = r.trajectory[i].cell;
                let earlier = r.trajectory[..i].iter().filter(|q| q.cell == cell).count() as u32;
                assert_eq!(m.visits, earlier, "seed {seed} step {i}");
                assert_eq!(m.prev, i.checked_sub(1).map(|j| p.2[j]), "seed {seed} step {i}");
            }
        }
    }

    #[test]
    fn names_and_parsing() {
        for s in FeatureSet::ALL {
            assert_eq!(s.to_string().parse::<FeatureSet>().unwrap(), s);
            assert_eq!(FeatureSet::from_len(s.len()), Some(s));
            assert_eq!(&s.names()[..11], &FEATURE_NAMES);
        }
        assert_eq!(FeatureSet::default(), FeatureSet::Paper);
        assert_eq!(serde_json::to_string(&FeatureSet::Memory).unwrap(), "\"memory\"");
        let mut v = Vec::new();
        FeatureSet::Memory.extend_row(&[0.5; 11], MemoryState { prev: None, visits: 4 }, &mut v);
        FeatureSet::Paper.extend_row(&[0.5; 11], MemoryState::default(), &mut v);
        assert_eq!(v.len(), 24);
        assert_eq!(&v[11..13], &[8.0, 4.0]);
    }
}
