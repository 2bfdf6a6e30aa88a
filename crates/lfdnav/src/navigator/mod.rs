//! [`Navigator`]: a trained policy driving a robot of your own — its eight readings, its pose and
//! the goal in, the action out, tick by tick, in cells or in metres.
//!
//! Each tick the navigator computes every column of the model's feature set from what the robot
//! has: the readings are `d1..d8`; GR and DR come from the pose and the goal
//! ([`core::observe::goal_region`](lfdnav_core::observe::goal_region),
//! [`core::observe::goal_distance`](lfdnav_core::observe::goal_distance)); DG, which the paper
//! defines by a line of sight on the true map, by [`GoalSight::Sonar`](lfdnav_core::GoalSight)
//! from the readings ([`core::observe::sensed_observation`](lfdnav_core::observe::sensed_observation));
//! the memory columns from the episode's own history, kept by the project's
//! [`MemoryTracker`](lfdnav_core::MemoryTracker) on a window that grows as the robot travels
//! (exactly: see `growing.rs`). The action is the project's one model → policy adapter
//! ([`crate::policy::owned_classifier_policy`] / [`crate::policy::classifier_policy_on`]).
//!
//! With a map frame ([`Navigator::with_frame`], the [`MapFrame`] of a ROS map) poses may be
//! given in metres and radians, readings in metres, and every pose is checked against the
//! frame; outside it counts as blocked, as the simulator's map border does, so a navigator with
//! the frame of a simulated map acts exactly as the simulator's episode runner with
//! [`GoalSight::Sonar`](lfdnav_core::GoalSight) (`docs/navigator.md`).

pub(crate) mod error; // NavigatorError: what the navigator refuses, naming the argument
mod growing; // GrowingMemory: the tracker on a window that grows, replayed exactly
mod units; // MetricPose, Command: metres and radians in a map frame

use std::path::Path;

pub use error::NavigatorError;
pub use units::{Command, MetricPose};

use crate::policy::{classifier_policy_on, owned_classifier_policy, ClassifierPolicy};
use crate::{Result, N_ACTIONS};
use growing::GrowingMemory;
use lfdnav_core::memory::{FeatureSet, MemoryState};
use lfdnav_core::observe::sensed_observation;
use lfdnav_core::{Action, Cell, MapFrame, Observation, Pose, SonarNoise};
use lfdnav_ml::Classifier;

/// A trained policy driving a robot from its readings, pose and goal (see the module docs).
///
/// Call [`Navigator::reset`] with the start pose and the goal, then [`Navigator::act`] once per
/// control tick with the eight readings (in cells, `d1` along the heading, then every 45° to the
/// left) and the pose, the start pose first; move the robot by the action and call again. The
/// metric calls ([`Navigator::reset_metres`], [`Navigator::act_metres`]) take metres and radians
/// in the frame of [`Navigator::with_frame`].
///
/// ```
/// use lfdnav::prelude::*;
/// // A "model" that always predicts class 0 (forward), on the full feature set.
/// let data = Dataset::new(vec![0.0; 38 * 2], 38, vec![0, 0], 8)?;
/// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
/// let mut nav = Navigator::owning(model, FeatureSet::Full, 10.0)?;
/// let east = Heading::new(0).unwrap();
/// nav.reset(Pose::new(Cell::new(0, 0), east), Cell::new(3, 0))?;
/// let mut pose = Pose::new(Cell::new(0, 0), east);
/// for _ in 0..3 {
///     let action = nav.act(&[10.0; 8], pose)?;
///     pose = pose.after(action);
/// }
/// assert_eq!(pose.cell, Cell::new(3, 0));
/// assert_eq!(nav.memory().prev, Some(Action::Forward));
/// // Bad input names its argument.
/// assert_eq!(nav.act(&[10.0; 7], pose).unwrap_err().argument(), "readings");
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub struct Navigator<'m> {
    policy: ClassifierPolicy<'m>,
    sonar_range: f32,
    /// The noise model the memory columns' map is kept for (a belief map unless clean).
    sonar_noise: SonarNoise,
    frame: Option<MapFrame>,
    trip: Option<Trip>,
}

/// One trip from `reset` on.
struct Trip {
    start: Pose,
    goal: Cell,
    /// `None` until the first tick.
    memory: Option<GrowingMemory>,
    observation: Observation,
    last: Option<Action>,
}

/// The farthest a navigator without a frame lets a cell lie from the origin, in cells.
pub const MAX_CELL_COORDINATE: i32 = 1 << 24;

impl std::fmt::Debug for Navigator<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Navigator")
            .field("features", &self.features())
            .field("sonar_range", &self.sonar_range)
            .field("frame", &self.frame)
            .finish_non_exhaustive()
    }
}

/// The navigator's refusal of a model, feature set or sonar range.
fn unsupported(what: &'static str, reason: impl Into<String>) -> crate::Error {
    NavigatorError::Unsupported { what, reason: reason.into() }.into()
}

/// Checks what a navigator is made of: a finite positive range, a model with at most one class
/// per action.
fn check_parts(n_classes: usize, sonar_range: f32) -> Result<()> {
    if !(sonar_range.is_finite() && sonar_range > 0.0) {
        return Err(unsupported("sonar_range", format!("{sonar_range} is not a positive number of cells")));
    }
    if n_classes > N_ACTIONS {
        return Err(unsupported(
            "model",
            format!("it has {n_classes} classes; a policy has at most {N_ACTIONS}"),
        ));
    }
    Ok(())
}

impl Navigator<'static> {
    /// The navigator of a model file (`lfdnav train`, `lfdnav dagger`, a vote, an XGBoost JSON):
    /// the feature set, sonar range and training noise its file records
    /// ([`crate::model_file::load_policy_model`], [`Navigator::with_sonar_noise`]). Errors when
    /// the file cannot be read or is no navigation policy, or the navigator cannot serve its
    /// feature set or range.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let file = crate::model_file::load_policy_model(path.as_ref())?;
        let noise = crate::model_needs::trained_noise(&file.needs);
        Navigator::owning(file.model, file.needs.features, file.needs.sonar_range)?.with_sonar_noise(noise)
    }

    /// The navigator of `model` (moved in), reading the rows of `features`, trained on sonars of
    /// range `sonar_range` cells. Errors when the model does not take that set's features, has
    /// more classes than actions, or the range is not a positive number.
    pub fn owning<C: Classifier + Send + 'static>(
        model: C,
        features: FeatureSet,
        sonar_range: f32,
    ) -> Result<Self> {
        check_parts(model.n_classes(), sonar_range)?;
        Navigator::of_policy(owned_classifier_policy(model, features), sonar_range)
    }
}

impl<'m> Navigator<'m> {
    /// The navigator of an adapted policy (its parts checked), no frame, no trip; a model the
    /// adapter refused is an error naming `model`.
    fn of_policy(policy: Result<ClassifierPolicy<'m>>, sonar_range: f32) -> Result<Self> {
        let policy = policy.map_err(|e| unsupported("model", e.to_string()))?;
        Ok(Navigator { policy, sonar_range, sonar_noise: SonarNoise::CLEAN, frame: None, trip: None })
    }

    /// This navigator for sonars whose readings err as `noise` does (clean by default;
    /// [`Navigator::from_file`] takes the noise the model was trained under, the best guess when
    /// the robot's own is not given): the memory columns are then read from a log-odds belief
    /// map of the readings tuned for that noise, as the simulator's episodes under it read them
    /// ([`MemoryMap`](lfdnav_core::memory::MemoryMap)). Give the noise the robot's sonars
    /// really have: a belief map tuned for another noise than the readings' misleads the
    /// policy (a policy trained under σ 0.1 fell from 92.5 to 7.5 % noise-free with its memory
    /// kept for σ 0.1, `docs/learning-vs-planning.md` §9). Ends any trip. Errors, naming
    /// `sonar_noise`, on a noise model that is not valid.
    ///
    /// ```
    /// use lfdnav::prelude::*;
    /// let data = Dataset::new(vec![0.0; 38 * 2], 38, vec![0, 0], 8)?;
    /// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
    /// let nav = Navigator::new(&model, FeatureSet::Full, 10.0)?.with_sonar_noise(SonarNoise::INDOOR)?;
    /// assert_eq!(nav.sonar_noise(), SonarNoise::INDOOR);
    /// let bad = SonarNoise { short: -0.5, ..SonarNoise::CLEAN };
    /// let e = Navigator::new(&model, FeatureSet::Full, 10.0)?.with_sonar_noise(bad).unwrap_err();
    /// assert!(e.to_string().starts_with("sonar_noise: "), "{e}");
    /// # Ok::<(), lfdnav::Error>(())
    /// ```
    pub fn with_sonar_noise(mut self, noise: SonarNoise) -> Result<Self> {
        noise.check().map_err(|e| unsupported("sonar_noise", e.to_string()))?;
        self.sonar_noise = noise;
        self.trip = None;
        Ok(self)
    }

    /// The noise model of the readings the memory columns are kept for.
    pub fn sonar_noise(&self) -> SonarNoise {
        self.sonar_noise
    }

    /// The navigator of a borrowed `model`, as [`Navigator::owning`].
    ///
    /// ```
    /// use lfdnav::prelude::*;
    /// let data = Dataset::new(vec![0.0; 11 * 2], 11, vec![0, 0], 8)?;
    /// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
    /// assert!(Navigator::new(&model, FeatureSet::Paper, 10.0).is_ok());
    /// let e = Navigator::new(&model, FeatureSet::Memory, 10.0).unwrap_err().to_string();
    /// assert!(e.starts_with("model: "), "{e}");
    /// let e = Navigator::new(&model, FeatureSet::Paper, -1.0).unwrap_err().to_string();
    /// assert!(e.starts_with("sonar_range: "), "{e}");
    /// # Ok::<(), lfdnav::Error>(())
    /// ```
    pub fn new<C: Classifier + Sync + ?Sized>(
        model: &'m C,
        features: FeatureSet,
        sonar_range: f32,
    ) -> Result<Self> {
        check_parts(model.n_classes(), sonar_range)?;
        Navigator::of_policy(classifier_policy_on(model, features), sonar_range)
    }

    /// This navigator in the map frame `frame`: poses and readings may be given in metres, and
    /// every pose must lie in the frame (outside it counts as blocked). Ends any trip.
    ///
    /// ```
    /// use lfdnav::prelude::*;
    /// let data = Dataset::new(vec![0.0; 11 * 2], 11, vec![0, 0], 8)?;
    /// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
    /// let frame = MapFrame::new(0.05, [-1.0, -1.0, 0.0], 40, 40)?; // 2 m x 2 m
    /// let mut nav = Navigator::owning(model, FeatureSet::Paper, 10.0)?.with_frame(frame);
    /// // The start in the middle of a cell (a point on a cell's edge may round either way).
    /// nav.reset_metres(MetricPose::new(-0.875, -0.875, 0.0), (0.5, -0.9))?;
    /// let c = nav.act_metres(&[0.5; 8], MetricPose::new(-0.875, -0.875, 0.1))?;
    /// assert_eq!(c.action, Action::Forward);
    /// let m = c.metric.unwrap();
    /// assert!((m.x + 0.825).abs() < 1e-9 && m.yaw == 0.0, "{m:?}"); // one cell East
    /// // A reading beyond the range (10 cells = 0.5 m), a pose outside the frame: errors.
    /// assert_eq!(nav.act_metres(&[0.6; 8], MetricPose::new(-0.85, -0.9, 0.0)).unwrap_err().argument(), "readings");
    /// assert_eq!(nav.act_metres(&[0.5; 8], MetricPose::new(1.5, 0.0, 0.0)).unwrap_err().argument(), "pose");
    /// # Ok::<(), lfdnav::Error>(())
    /// ```
    pub fn with_frame(mut self, frame: MapFrame) -> Self {
        self.frame = Some(frame);
        self.trip = None;
        self
    }

    /// The feature set the model reads.
    pub fn features(&self) -> FeatureSet {
        self.policy.features()
    }

    /// The model's sonar range, in cells: the longest reading it accepts.
    pub fn sonar_range(&self) -> f32 {
        self.sonar_range
    }

    /// The map frame, when given.
    pub fn frame(&self) -> Option<&MapFrame> {
        self.frame.as_ref()
    }

    /// Starts a trip from `start` to `goal` (cells), forgetting the last one. Errors when either
    /// lies outside the frame (or beyond [`MAX_CELL_COORDINATE`] without one), or the goal is the
    /// start cell.
    pub fn reset(&mut self, start: Pose, goal: Cell) -> std::result::Result<(), NavigatorError> {
        self.check_cell(start.cell, "start")?;
        self.check_cell(goal, "goal")?;
        if goal == start.cell {
            return Err(NavigatorError::GoalAtStart { x: goal.x, y: goal.y });
        }
        self.trip = Some(Trip { start, goal, memory: None, observation: Observation::default(), last: None });
        Ok(())
    }

    /// [`Navigator::reset`] in metres and radians: `start` in the frame, `goal` as `(x, y)`.
    pub fn reset_metres(
        &mut self,
        start: MetricPose,
        goal: (f64, f64),
    ) -> std::result::Result<(), NavigatorError> {
        let frame = self.frame.as_ref().ok_or(NavigatorError::NoFrame)?;
        let start = start.to_grid(frame, "start")?;
        let goal = units::point_to_cell(frame, goal.0, goal.1, "goal")?;
        self.reset(start, goal)
    }

    /// The action at this tick: the robot at `pose` reads `readings` (8, in cells, each from 0
    /// to [`Navigator::sonar_range`]). The first tick after [`Navigator::reset`] must be at its
    /// start pose; every later one after the robot has taken the step of the last action (or
    /// whatever step it really took). Errors, changing nothing, on bad readings or a pose
    /// outside the frame.
    pub fn act(&mut self, readings: &[f32], pose: Pose) -> std::result::Result<Action, NavigatorError> {
        if readings.len() != 8 {
            return Err(NavigatorError::ReadingCount { got: readings.len() });
        }
        let range = self.sonar_range;
        for (index, &d) in readings.iter().enumerate() {
            if !(d >= 0.0 && d <= range) {
                return Err(NavigatorError::Reading {
                    index,
                    value: d as f64,
                    range: range as f64,
                    unit: "cells",
                });
            }
        }
        self.check_cell(pose.cell, "pose")?;
        let d: [f32; 8] = readings.try_into().expect("8 readings");
        let features = self.features();
        let bounds = self.frame.as_ref().map(|f| (f.width(), f.height()));
        let trip = self.trip.as_mut().ok_or(NavigatorError::NotReset)?;
        let observation = sensed_observation(pose, trip.goal, &d, range);
        match (&mut trip.memory, trip.last) {
            (Some(memory), Some(last)) => memory.record(last, pose, &observation),
            _ => {
                if pose != trip.start {
                    return Err(NavigatorError::NotAtStart {
                        start: format!("{:?}", trip.start),
                        got: format!("{pose:?}"),
                    });
                }
                let sonars = (range, self.sonar_noise);
                trip.memory = Some(GrowingMemory::start(features, sonars, bounds, pose, &observation));
            }
        }
        trip.observation = observation;
        let memory = trip.memory.as_ref().map(GrowingMemory::state).unwrap_or_default();
        let action = self.policy.act_on(&observation, memory);
        trip.last = Some(action);
        Ok(action)
    }

    /// [`Navigator::act`] in metres and radians: `readings` in metres (each from 0 to the range
    /// times the frame's resolution), `pose` in the frame. Returns the action with the cell and
    /// heading it leads to, in cells and in metres.
    pub fn act_metres(
        &mut self,
        readings: &[f64],
        pose: MetricPose,
    ) -> std::result::Result<Command, NavigatorError> {
        let frame = self.frame.ok_or(NavigatorError::NoFrame)?;
        if readings.len() != 8 {
            return Err(NavigatorError::ReadingCount { got: readings.len() });
        }
        let metres = frame.metres(self.sonar_range as f64);
        let mut cells = [0f32; 8];
        for (index, (&m, c)) in readings.iter().zip(&mut cells).enumerate() {
            *c = frame.cells(m) as f32;
            if !(m >= 0.0 && *c <= self.sonar_range) {
                return Err(NavigatorError::Reading { index, value: m, range: metres, unit: "m" });
            }
        }
        let grid = pose.to_grid(&frame, "pose")?;
        let action = self.act(&cells, grid)?;
        Ok(Command::new(action, grid, Some(&frame)))
    }

    /// The observation of the last tick (`d1..d8, gr, dg, dr`, DG from the readings); zeros
    /// before the first.
    pub fn observation(&self) -> Observation {
        self.trip.as_ref().map(|t| t.observation).unwrap_or_default()
    }

    /// The memory of the last tick (the columns the feature set reads; the others 0).
    pub fn memory(&self) -> MemoryState {
        self.trip.as_ref().and_then(|t| t.memory.as_ref()).map(GrowingMemory::state).unwrap_or_default()
    }

    /// The goal of the current trip.
    pub fn goal(&self) -> Option<Cell> {
        self.trip.as_ref().map(|t| t.goal)
    }

    /// Errors naming `what` when `cell` lies outside the frame, or beyond
    /// [`MAX_CELL_COORDINATE`] without one.
    fn check_cell(&self, cell: Cell, what: &'static str) -> std::result::Result<(), NavigatorError> {
        let shown = || format!("({}, {})", cell.x, cell.y);
        match &self.frame {
            Some(frame) => units::check_cell(frame, cell, what, shown),
            None if cell.x.abs() <= MAX_CELL_COORDINATE && cell.y.abs() <= MAX_CELL_COORDINATE => Ok(()),
            None => Err(NavigatorError::OutsideFrame {
                what,
                position: shown(),
                width: 2 * MAX_CELL_COORDINATE as usize + 1,
                height: 2 * MAX_CELL_COORDINATE as usize + 1,
            }),
        }
    }
}

#[cfg(test)]
mod tests;
