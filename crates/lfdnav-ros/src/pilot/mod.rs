//! [`Pilot`]: the node's tick state machine, with no ROS in it. Messages come in
//! ([`Pilot::on_scan`], [`Pilot::on_range`], [`Pilot::on_odometry`], [`Pilot::on_goal`],
//! [`Pilot::on_malformed`]); each control tick ([`Pilot::tick`]) gives the velocity to publish
//! and what happened, for the log.
//!
//! A trip: a goal arrives → the navigator is reset at the robot's pose (the goal refused when it
//! is outside the map, on an obstacle, or — with a map — has no path to it) → each step the
//! navigator's command is followed by the [`StepController`] until the target cell is reached →
//! the robot stops, waits for readings taken after it stopped, and asks the navigator again →
//! at the goal cell it stops for good. Every fault stops the robot (a zero velocity) with a
//! reason: readings or odometry that stop arriving (a hold, resumed when they come back), a
//! malformed message (a hold until a good one), a sensor that does not fit the model
//! (stopped), a navigator error or too many steps (stopped); a new goal starts afresh.

use lfdnav::core::planning::astar;
use lfdnav::prelude::{Cell, OccupancyGrid};
use lfdnav::{Command, MetricPose, Navigator, NavigatorError};

use crate::controller::{Progress, StepController, Velocity};
use crate::msgs::{LaserScan, Odometry, PoseStamped, Range};
use crate::sensors::{ReadingError, SonarRing};

/// Why the robot was stopped for good (until a new goal).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Fault {
    /// The navigator refused the goal (outside the map, not a number, ...).
    #[error("goal refused: {0}")]
    Goal(NavigatorError),
    /// The goal cannot be reached on the map.
    #[error("goal unreachable: ({x:.3} m, {y:.3} m) {why}")]
    Unreachable {
        /// The goal's x, metres.
        x: f64,
        /// The goal's y, metres.
        y: f64,
        /// Why.
        why: &'static str,
    },
    /// The robot stands on an obstacle of the map (or within its radius of one).
    #[error(
        "pose: the robot's cell ({x}, {y}) is an obstacle of the map, or within the robot's radius of \
         one: are the map and the odometry in one frame?"
    )]
    StartBlocked {
        /// The cell's column.
        x: i32,
        /// The cell's row.
        y: i32,
    },
    /// The navigator refused a tick (a pose outside the map, ...).
    #[error("navigator: {0}")]
    Navigator(NavigatorError),
    /// The sensors do not fit the model.
    #[error("sensor layout: {0}")]
    Layout(ReadingError),
    /// The navigator chose a step into an obstacle or off the map: not taken.
    #[error("step: {action:?} leads to cell ({x}, {y}), {why}; not taken")]
    UnsafeStep {
        /// The action.
        action: lfdnav::prelude::Action,
        /// The target cell's column.
        x: i32,
        /// The target cell's row.
        y: i32,
        /// `outside the map` or `an obstacle of the map`.
        why: &'static str,
    },
    /// A goal message that could not be read (the trip it interrupted ends).
    #[error("goal: {0}")]
    MalformedGoal(String),
    /// The goal was not reached within the step budget.
    #[error("goal not reached in {steps} steps (--max-steps): the policy may be looping")]
    TooManySteps {
        /// The budget.
        steps: usize,
    },
}

/// The kinds of message a pilot reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// Range readings (`Range`, `LaserScan`).
    Readings,
    /// `Odometry`.
    Odometry,
    /// The goal (`PoseStamped`).
    Goal,
}

/// What a tick reports, for the log.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A trip started towards the goal (metres) from the cell.
    TripStarted {
        /// The goal, metres.
        goal: (f64, f64),
        /// The start cell.
        start: Cell,
    },
    /// The navigator chose the next step.
    Step(Command),
    /// The goal cell is reached after this many steps.
    Arrived {
        /// Steps taken.
        steps: usize,
    },
    /// The robot is stopped for good.
    Stopped(Fault),
    /// The robot holds still for this reason (it resumes on its own).
    Hold(String),
    /// The hold is over.
    Resumed,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Event::TripStarted { goal, start } => {
                write!(f, "trip to ({:.3} m, {:.3} m) from cell ({}, {})", goal.0, goal.1, start.x, start.y)
            }
            Event::Step(c) => {
                let m = c.metric.unwrap_or(MetricPose::new(f64::NAN, f64::NAN, f64::NAN));
                write!(
                    f,
                    "step {:?} to cell ({}, {}) = ({:.3} m, {:.3} m, yaw {:.3})",
                    c.action, c.target.cell.x, c.target.cell.y, m.x, m.y, m.yaw
                )
            }
            Event::Arrived { steps } => write!(f, "arrived at the goal after {steps} steps; stopped"),
            Event::Stopped(fault) => write!(f, "STOPPED: {fault}"),
            Event::Hold(why) => write!(f, "HOLD (zero twist): {why}"),
            Event::Resumed => write!(f, "resumed"),
        }
    }
}

/// What a [`Pilot`] needs besides the navigator.
#[derive(Debug, Clone)]
pub struct PilotConfig {
    /// Follows each step.
    pub controller: StepController,
    /// Readings older than this stop the robot, seconds.
    pub reading_timeout: f64,
    /// Odometry older than this stops the robot, seconds.
    pub odometry_timeout: f64,
    /// Steps a trip may take.
    pub max_steps: usize,
    /// What the readings come from (topics), for messages.
    pub readings_source: String,
    /// What the odometry comes from (a topic), for messages.
    pub odometry_source: String,
}

/// Why the robot holds still.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Hold {
    /// The odometry could not be read.
    MalformedOdometry,
    /// A reading could not be read.
    MalformedReadings,
    /// No odometry lately.
    StaleOdometry,
    /// No readings lately.
    StaleReadings,
}

/// Where a trip is.
#[derive(Debug, Clone, PartialEq)]
enum State {
    /// No goal yet.
    Idle,
    /// A goal came; the trip starts at the next tick with fresh inputs.
    Starting((f64, f64)),
    /// Following a step.
    Driving(Command),
    /// At a step's end: waiting for readings that arrived after this time.
    Deciding(f64),
    /// At the goal.
    Arrived,
    /// Stopped by a fault.
    Stopped(Fault),
}

/// The node's logic (see the module docs).
pub struct Pilot {
    navigator: Navigator<'static>,
    map: Option<OccupancyGrid>,
    ring: SonarRing,
    config: PilotConfig,
    odometry: Option<(MetricPose, f64)>,
    malformed_readings: Option<String>,
    malformed_odometry: Option<String>,
    hold: Option<(Hold, String)>,
    pending: Vec<Event>,
    state: State,
    steps: usize,
}

impl Pilot {
    /// A pilot driving by `navigator` (which must have a frame), reading `ring`, checking goals
    /// on `map` when given.
    pub fn new(
        navigator: Navigator<'static>,
        map: Option<OccupancyGrid>,
        ring: SonarRing,
        config: PilotConfig,
    ) -> Self {
        Pilot {
            navigator,
            map,
            ring,
            config,
            odometry: None,
            malformed_readings: None,
            malformed_odometry: None,
            hold: None,
            pending: Vec::new(),
            state: State::Idle,
            steps: 0,
        }
    }

    /// The navigator.
    pub fn navigator(&self) -> &Navigator<'static> {
        &self.navigator
    }

    /// Whether the robot is at the goal.
    pub fn arrived(&self) -> bool {
        self.state == State::Arrived
    }

    /// The fault that stopped the robot, if one did.
    pub fn fault(&self) -> Option<&Fault> {
        match &self.state {
            State::Stopped(f) => Some(f),
            _ => None,
        }
    }

    /// A `LaserScan` from `topic` arrived at `now` (seconds).
    pub fn on_scan(&mut self, topic: &str, msg: &LaserScan, now: f64) {
        let result = self.ring.record_scan(topic, msg, now);
        self.after_reading(result);
    }

    /// The `Range` of sonar `index` from `topic` arrived at `now`.
    pub fn on_range(&mut self, index: usize, topic: &str, msg: &Range, now: f64) {
        let result = self.ring.record_range(index, topic, msg, now);
        self.after_reading(result);
    }

    /// Odometry arrived at `now`; its pose is taken in the map frame.
    pub fn on_odometry(&mut self, msg: &Odometry, now: f64) {
        let p = &msg.pose.pose;
        let pose = MetricPose::new(p.position.x, p.position.y, p.orientation.yaw());
        if [pose.x, pose.y, pose.yaw].iter().all(|v| v.is_finite()) {
            self.odometry = Some((pose, now));
            self.malformed_odometry = None;
        } else {
            self.odometry = None;
            self.malformed_odometry = Some(format!(
                "{}: malformed message (the pose {pose:?} is not finite)",
                self.config.odometry_source
            ));
        }
    }

    /// A goal arrived: the trip starts (afresh) at the next tick.
    pub fn on_goal(&mut self, msg: &PoseStamped) {
        self.state = State::Starting((msg.pose.position.x, msg.pose.position.y));
        self.steps = 0;
    }

    /// A message of `input` from `topic` that could not be read arrived: the robot holds until a
    /// good one of its kind comes (a malformed goal ends the trip).
    pub fn on_malformed(&mut self, input: Input, topic: &str, reason: &str) {
        let why = format!("{topic}: malformed message ({reason})");
        match input {
            Input::Readings => {
                self.ring.clear();
                self.malformed_readings = Some(why);
            }
            Input::Odometry => {
                self.odometry = None;
                self.malformed_odometry = Some(why);
            }
            Input::Goal => {
                if !matches!(self.state, State::Idle) {
                    let fault = Fault::MalformedGoal(why);
                    self.pending.push(Event::Stopped(fault.clone()));
                    self.state = State::Stopped(fault);
                } else {
                    self.pending.push(Event::Hold(why));
                }
            }
        }
    }

    /// One control tick at `now`: the velocity to publish and what happened.
    pub fn tick(&mut self, now: f64) -> (Velocity, Vec<Event>) {
        let mut events = std::mem::take(&mut self.pending);
        if matches!(self.state, State::Idle | State::Arrived | State::Stopped(_)) {
            return (Velocity::ZERO, events);
        }
        let hold = self.hold_reason(now);
        // Logged when the reason changes, not each tick its age grows.
        if hold.as_ref().map(|h| h.0) != self.hold.as_ref().map(|h| h.0) {
            events.push(match &hold {
                Some((_, why)) => Event::Hold(why.clone()),
                None => Event::Resumed,
            });
        }
        self.hold = hold;
        let (Some((pose, _)), Some((readings, taken)), None) =
            (self.odometry, self.ring.readings(), &self.hold)
        else {
            return (Velocity::ZERO, events);
        };
        let velocity = match self.state.clone() {
            State::Starting(goal) => match self.start(pose, goal) {
                Ok(start) => {
                    events.push(Event::TripStarted { goal, start });
                    self.decide(&readings, pose, &mut events)
                }
                Err(fault) => self.stop(fault, &mut events),
            },
            State::Driving(command) => {
                let target = command.metric.expect("a navigator with a frame gives metres");
                match self.config.controller.steer(pose, target) {
                    Progress::Driving(v) => v,
                    Progress::Reached => {
                        self.steps += 1;
                        self.state = State::Deciding(now);
                        self.at_step_end(pose, &mut events)
                    }
                }
            }
            State::Deciding(since) if taken >= since => self.decide(&readings, pose, &mut events),
            _ => Velocity::ZERO,
        };
        (velocity, events)
    }

    /// Why the robot must hold now, if it must: the kind of hold and the reason.
    fn hold_reason(&self, now: f64) -> Option<(Hold, String)> {
        if let Some(m) = &self.malformed_odometry {
            return Some((Hold::MalformedOdometry, m.clone()));
        }
        if let Some(m) = &self.malformed_readings {
            return Some((Hold::MalformedReadings, m.clone()));
        }
        let c = &self.config;
        let stale = |kind: Hold, what: &str, at: Option<f64>, timeout: f64| match at {
            None => Some((kind, format!("{what}: none received yet"))),
            Some(at) if now - at > timeout => {
                Some((kind, format!("{what}: none for {:.2} s (timeout {timeout} s)", now - at)))
            }
            Some(_) => None,
        };
        stale(Hold::StaleOdometry, &c.odometry_source, self.odometry.map(|o| o.1), c.odometry_timeout)
            .or_else(|| {
                stale(
                    Hold::StaleReadings,
                    &c.readings_source,
                    self.ring.readings().map(|r| r.1),
                    c.reading_timeout,
                )
            })
    }

    /// Starts the trip: the navigator reset at `pose`, the goal checked on the map.
    fn start(&mut self, pose: MetricPose, goal: (f64, f64)) -> Result<Cell, Fault> {
        let unreachable = |why| Fault::Unreachable { x: goal.0, y: goal.1, why };
        self.navigator.reset_metres(pose, goal).map_err(Fault::Goal)?;
        let frame = *self.navigator.frame().expect("the pilot's navigator has a frame");
        let start = pose.to_grid(&frame, "pose").map_err(Fault::Goal)?.cell;
        let goal_cell = frame.to_cell(goal.0, goal.1).expect("reset checked the goal");
        if let Some(map) = &self.map {
            if map.is_blocked(start) {
                return Err(Fault::StartBlocked { x: start.x, y: start.y });
            }
            if map.is_blocked(goal_cell) {
                return Err(unreachable("is on an obstacle of the map, or within the robot's radius of one"));
            }
            if astar(map, start, goal_cell).is_none() {
                return Err(unreachable("has no path to it from the robot's cell on the map"));
            }
        }
        self.steps = 0;
        Ok(start)
    }

    /// At the end of a step: arrived, out of steps, or on to deciding the next.
    fn at_step_end(&mut self, pose: MetricPose, events: &mut Vec<Event>) -> Velocity {
        let frame = *self.navigator.frame().expect("the pilot's navigator has a frame");
        let cell = frame.to_cell(pose.x, pose.y);
        if cell.is_some() && cell == self.navigator.goal() {
            self.state = State::Arrived;
            events.push(Event::Arrived { steps: self.steps });
        } else if self.steps >= self.config.max_steps {
            return self.stop(Fault::TooManySteps { steps: self.config.max_steps }, events);
        }
        Velocity::ZERO
    }

    /// Asks the navigator for the next step and starts following it.
    fn decide(&mut self, readings: &[f64; 8], pose: MetricPose, events: &mut Vec<Event>) -> Velocity {
        let frame = *self.navigator.frame().expect("the pilot's navigator has a frame");
        let limit = self.navigator.sonar_range();
        // The ring clamps to the model's range in metres; keep the cells within it too.
        let readings = readings.map(|m| {
            let mut m = m.min(frame.metres(limit as f64));
            while frame.cells(m) as f32 > limit {
                m = m.next_down();
            }
            m
        });
        match self.navigator.act_metres(&readings, pose) {
            Ok(command) => {
                events.push(Event::Step(command));
                let cell = command.target.cell;
                let inside = cell.x >= 0
                    && cell.y >= 0
                    && (cell.x as usize) < frame.width()
                    && (cell.y as usize) < frame.height();
                let blocked = inside && self.map.as_ref().is_some_and(|m| m.is_blocked(cell));
                if !inside || blocked {
                    let why = if inside { "an obstacle of the map" } else { "outside the map" };
                    return self.stop(
                        Fault::UnsafeStep { action: command.action, x: cell.x, y: cell.y, why },
                        events,
                    );
                }
                self.state = State::Driving(command);
                let target = command.metric.expect("a navigator with a frame gives metres");
                match self.config.controller.steer(pose, target) {
                    Progress::Driving(v) => v,
                    Progress::Reached => Velocity::ZERO,
                }
            }
            Err(e) => self.stop(Fault::Navigator(e), events),
        }
    }

    /// Stops for good.
    fn stop(&mut self, fault: Fault, events: &mut Vec<Event>) -> Velocity {
        events.push(Event::Stopped(fault.clone()));
        self.state = State::Stopped(fault);
        Velocity::ZERO
    }

    /// After a reading: a malformed one holds the robot, one that does not fit stops it.
    fn after_reading(&mut self, result: Result<(), ReadingError>) {
        match result {
            Ok(()) => self.malformed_readings = None,
            Err(e @ (ReadingError::NotADistance { .. } | ReadingError::BadScan { .. })) => {
                self.ring.clear();
                self.malformed_readings = Some(format!("malformed message: {e}"));
            }
            Err(e) => {
                if !matches!(self.state, State::Stopped(_)) {
                    let fault = Fault::Layout(e);
                    self.pending.push(Event::Stopped(fault.clone()));
                    self.state = State::Stopped(fault);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
