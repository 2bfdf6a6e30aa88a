//! [`Replanner`]: replanning on a map of what the sonars have shown — A\* with the freespace
//! assumption. [`ReplanPolicy`] plans on the three-state [`SensedMap`], which believes every echo;
//! [`BeliefReplanPolicy`] on the log-odds [`BeliefMap`], which weighs them (the maps implement
//! [`SonarMap`]).
//!
//! Each step the policy adds the sonar readings to its [`SensedMap`], then checks the rest of its
//! plan: when the plan no longer starts at the robot's cell, or one of its steps crosses a cell or
//! a diagonal step the sonars have now seen blocked, it searches again with [`AStar`] on
//! [`SensedMap::step_graph`] (unknown cells free, the robot's step rule: 8-connected, no corner
//! cutting, costs 1 and √2). It then turns onto the plan's first step.
//!
//! Replanning only when the plan is hit equals replanning every step up to ties: knowledge only
//! adds obstacles, so path costs on the sensed map only grow and a plan that is still free is
//! still optimal. The eight sonars cover the eight directions a step can take, so the first step
//! of a plan is always one the sensors have just proved legal: with noise-free sensors the robot
//! never collides. Each step either follows an optimal plan of the unchanged sensed map, whose
//! cost then falls by that step, or learns a new obstacle fact; there are finitely many of those,
//! so on a finite map the goal is reached whenever it is reachable.
//!
//! When the sensed map has no path left (the goal is unreachable from here: the sensed map only
//! ever blocks what really is blocked), the policy keeps moving by the first step the sensors
//! prove legal, in the expert's turn preference, until the step limit ends the episode.
//!
//! On a [`BeliefMap`] knowledge can also be withdrawn (a cell believed blocked cleared by later
//! readings): the policy then replans too, since a shorter path may have opened. With clean
//! sonars the belief map agrees with the sensed map and the two policies act alike.
//!
//! It reads only the pose, the route's goal, the sonar readings, the map's size and the sonar's
//! maximum range: never the world's occupancy grid or the goal's cost-to-go field.

use crate::baseline::belief::{BeliefMap, BeliefParams};
use crate::baseline::sensed::SensedMap;
use crate::episode::{Policy, StepContext};
use crate::grid::Cell;
use crate::planning::{AStar, StepGraph, TURN_PREFERENCE};
use crate::robot::{Action, Heading, Pose};
use crate::route::Route;
use crate::sonar_noise::SonarNoise;

/// A map of what the sonars have shown, that a [`Replanner`] plans on.
pub trait SonarMap: Clone + std::fmt::Debug {
    /// What a fresh map needs besides its size.
    type Settings: Clone + std::fmt::Debug + Default;

    /// A `width` × `height` map with nothing known.
    fn blank(width: usize, height: usize, settings: &Self::Settings) -> Self;
    /// Width in cells.
    fn width(&self) -> usize;
    /// Height in cells.
    fn height(&self) -> usize;
    /// Adds the readings of a robot at `pose` (see [`SensedMap::update`]); whether an obstacle
    /// was learned.
    fn update(&mut self, pose: Pose, sonars: &[f32], max_range: f32) -> bool;
    /// Whether the step is believed illegal.
    fn is_step_forbidden(&self, from: Cell, direction: Heading) -> bool;
    /// Whether every cell of the step's footprint is believed free.
    fn is_step_known_legal(&self, from: Cell, direction: Heading) -> bool;
    /// The graph a planner searches: unknown cells free, believed obstacles and illegal steps out.
    fn step_graph(&self) -> &StepGraph;
    /// How many times something stopped being believed blocked (0 for a map that only learns).
    fn cleared(&self) -> usize {
        0
    }
    /// Whether the robot at `from` may take the step now (a map of noisy readings allows only
    /// the steps it believes legal; one of exact readings, every step not forbidden).
    fn may_leave(&self, from: Cell, direction: Heading) -> bool {
        let _ = (from, direction);
        true
    }
}

impl SonarMap for SensedMap {
    type Settings = ();

    fn blank(width: usize, height: usize, _: &()) -> Self {
        SensedMap::new(width, height)
    }
    fn width(&self) -> usize {
        SensedMap::width(self)
    }
    fn height(&self) -> usize {
        SensedMap::height(self)
    }
    fn update(&mut self, pose: Pose, sonars: &[f32], max_range: f32) -> bool {
        SensedMap::update(self, pose, sonars, max_range)
    }
    fn is_step_forbidden(&self, from: Cell, direction: Heading) -> bool {
        SensedMap::is_step_forbidden(self, from, direction)
    }
    fn is_step_known_legal(&self, from: Cell, direction: Heading) -> bool {
        SensedMap::is_step_known_legal(self, from, direction)
    }
    fn step_graph(&self) -> &StepGraph {
        SensedMap::step_graph(self)
    }
}

/// What a [`BeliefMap`] is built for: the sonars' noise and the log-odds parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BeliefSettings {
    /// The noise of the sonars the map reads (checked).
    noise: SonarNoise,
    /// Its log-odds steps and thresholds (checked).
    params: BeliefParams,
}

impl SonarMap for BeliefMap {
    type Settings = BeliefSettings;

    fn blank(width: usize, height: usize, settings: &BeliefSettings) -> Self {
        BeliefMap::of_checked(width, height, settings.noise, settings.params)
    }
    fn width(&self) -> usize {
        BeliefMap::width(self)
    }
    fn height(&self) -> usize {
        BeliefMap::height(self)
    }
    fn update(&mut self, pose: Pose, sonars: &[f32], max_range: f32) -> bool {
        BeliefMap::update(self, pose, sonars, max_range)
    }
    fn is_step_forbidden(&self, from: Cell, direction: Heading) -> bool {
        BeliefMap::is_step_forbidden(self, from, direction)
    }
    fn is_step_known_legal(&self, from: Cell, direction: Heading) -> bool {
        BeliefMap::is_step_known_legal(self, from, direction)
    }
    fn step_graph(&self) -> &StepGraph {
        BeliefMap::step_graph(self)
    }
    fn cleared(&self) -> usize {
        BeliefMap::cleared(self)
    }
    fn may_leave(&self, from: Cell, direction: Heading) -> bool {
        BeliefMap::is_step_known_legal(self, from, direction)
    }
}

/// Replanning on the three-state sensed map, which believes every echo (module docs).
pub type ReplanPolicy = Replanner<SensedMap>;

/// Replanning on the log-odds belief map, which weighs the echoes (module docs).
pub type BeliefReplanPolicy = Replanner<BeliefMap>;

impl BeliefSettings {
    /// A belief map for sonars of `noise` with `params`, both checked
    /// ([`SonarNoise::check`], [`BeliefParams::check`]): the error names the value.
    ///
    /// ```
    /// use lfdnav_core::baseline::{BeliefParams, BeliefSettings};
    /// use lfdnav_core::SonarNoise;
    /// assert!(BeliefSettings::new(SonarNoise::HARSH, BeliefParams::GAUSSIAN).is_ok());
    /// let bad = BeliefParams { clamp: f32::NAN, ..BeliefParams::GAUSSIAN };
    /// let e = BeliefSettings::new(SonarNoise::HARSH, bad).unwrap_err();
    /// assert!(e.to_string().contains("belief clamp"), "{e}");
    /// ```
    pub fn new(noise: SonarNoise, params: BeliefParams) -> crate::Result<Self> {
        noise.check()?;
        params.check()?;
        Ok(BeliefSettings { noise, params })
    }

    /// A belief map for sonars of `noise`, with the parameters chosen for it
    /// ([`BeliefParams::tuned`]); `noise` is checked, the error names its key.
    ///
    /// ```
    /// use lfdnav_core::baseline::{BeliefParams, BeliefSettings};
    /// use lfdnav_core::SonarNoise;
    /// let s = BeliefSettings::tuned(SonarNoise::INDOOR).unwrap();
    /// assert_eq!(*s.params(), BeliefParams::OUTLIERS);
    /// ```
    pub fn tuned(noise: SonarNoise) -> crate::Result<Self> {
        Self::new(noise, BeliefParams::tuned(&noise))
    }

    /// The noise of the sonars the map reads.
    pub fn noise(&self) -> &SonarNoise {
        &self.noise
    }

    /// The map's log-odds steps and thresholds.
    pub fn params(&self) -> &BeliefParams {
        &self.params
    }
}

/// Replanning on a map of what the sonars have shown (module docs).
///
/// ```
/// use lfdnav_core::baseline::ReplanPolicy;
/// use lfdnav_core::episode::{run_episode, EpisodeConfig, Outcome};
/// use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
/// // A wall with one gap at the bottom, out of sonar range from the start.
/// let mut g = OccupancyGrid::new(40, 30);
/// g.fill_rect(20, 0, 21, 26, true);
/// let world = World::new(g, SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(2, 3), Cell::new(37, 3));
/// let mut policy = ReplanPolicy::new();
/// let r = run_episode(&world, &route, &mut policy, &EpisodeConfig::default(), 0).unwrap();
/// assert_eq!(r.outcome, Outcome::Success);
/// assert!(r.path_length > r.optimal_length.unwrap()); // it learned the wall on the way
/// assert!(policy.replans() > 1);
/// ```
#[derive(Debug, Clone)]
pub struct Replanner<M: SonarMap> {
    settings: M::Settings,
    map: Option<M>,
    /// `map.cleared()` when the plan was made.
    cleared: usize,
    goal: Option<Cell>,
    /// The current plan, start to goal; `plan[here]` is the robot's cell at the last step.
    plan: Vec<Cell>,
    here: usize,
    astar: AStar,
    replans: usize,
}

impl<M: SonarMap> Replanner<M> {
    /// A policy that knows nothing yet, on maps of the default settings.
    pub fn new() -> Self {
        Self::on(M::Settings::default())
    }

    /// A policy that knows nothing yet, on maps of `settings`.
    pub fn on(settings: M::Settings) -> Self {
        Replanner {
            settings,
            map: None,
            cleared: 0,
            goal: None,
            plan: Vec::new(),
            here: 0,
            astar: AStar::new(),
            replans: 0,
        }
    }

    /// The rest of the current plan, from the robot's cell at the last [`Policy::act`] to the
    /// goal; empty before the first step and when the sensed map has no path to the goal.
    pub fn plan(&self) -> &[Cell] {
        self.plan.get(self.here..).unwrap_or_default()
    }

    /// The map of the current episode (`None` before its first step).
    pub fn sensed(&self) -> Option<&M> {
        self.map.as_ref()
    }

    /// How many A\* searches the current episode has run.
    pub fn replans(&self) -> usize {
        self.replans
    }

    /// Whether `plan[from..]` still starts at `cell` and avoids everything seen blocked.
    fn plan_holds(&self, map: &M, from: usize, cell: Cell) -> bool {
        let rest = self.plan.get(from..).unwrap_or_default();
        let step = |w: &[Cell]| Heading::from_offset(w[1].x - w[0].x, w[1].y - w[0].y);
        // The first step must also be one the map lets the robot take now.
        let first_allowed = rest.get(..2).and_then(step).is_none_or(|d| map.may_leave(cell, d));
        rest.first() == Some(&cell)
            && first_allowed
            && rest.windows(2).all(|w| step(w).is_some_and(|d| !map.is_step_forbidden(w[0], d)))
    }
}

impl<M: SonarMap> Default for Replanner<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: SonarMap> Policy for Replanner<M> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let (width, height) = (ctx.world.grid().width(), ctx.world.grid().height());
        let goal = ctx.route.goal;
        let fresh = self.goal != Some(goal)
            || self.map.as_ref().is_none_or(|m| (m.width(), m.height()) != (width, height));
        if fresh {
            self.reset(ctx.route);
            self.goal = Some(goal);
        }
        let mut map = self.map.take().unwrap_or_else(|| M::blank(width, height, &self.settings));
        map.update(ctx.pose, ctx.observation.sonars(), ctx.world.sonar_config().max_range);
        let cell = ctx.pose.cell;
        // The robot should stand on the plan's next cell (it stays on plan[here] after a refused
        // step, which cannot happen noise-free, and elsewhere after a slip).
        let next = self.here + 1;
        let opened = map.cleared() != self.cleared;
        if !opened && self.plan_holds(&map, next, cell) {
            self.here = next;
        } else if opened || !self.plan_holds(&map, self.here, cell) {
            self.cleared = map.cleared();
            self.replans += 1;
            self.plan = self.astar.search(map.step_graph(), cell, goal).map(|p| p.cells).unwrap_or_default();
            self.here = 0;
        }
        let step =
            self.plan.get(self.here + 1).and_then(|n| Heading::from_offset(n.x - cell.x, n.y - cell.y));
        let heading = step.or_else(|| {
            // No path on the sensed map: the first step the sensors prove legal.
            TURN_PREFERENCE
                .iter()
                .map(|&t| ctx.pose.heading.turned(t))
                .find(|&d| map.is_step_known_legal(cell, d))
        });
        self.map = Some(map);
        heading.map_or(Action::Forward, |h| Action::turning(ctx.pose.heading, h))
    }

    fn reset(&mut self, route: &Route) {
        self.map = None;
        self.cleared = 0;
        self.goal = Some(route.goal);
        self.plan.clear();
        self.here = 0;
        self.replans = 0;
    }

    /// `false`: the action depends on the sensed map, i.e. on the whole history.
    fn is_deterministic(&self) -> bool {
        false
    }

    /// [`crate::memory::MemoryNeeds::NONE`]: it keeps its own map of what was sensed.
    fn memory_needs(&self) -> crate::memory::MemoryNeeds {
        crate::memory::MemoryNeeds::NONE
    }
}
