//! [`NavigatorError`]: what a [`Navigator`](super::Navigator) refuses, each naming the argument.

/// Bad input to a [`Navigator`](super::Navigator): every message starts with the argument it is
/// about (`readings`, `pose`, `goal`, `model`, ...), so a caller can tell which one to fix.
///
/// ```
/// use lfdnav::NavigatorError;
/// let e = NavigatorError::ReadingCount { got: 7 };
/// assert_eq!(e.argument(), "readings");
/// assert!(e.to_string().starts_with("readings: expected 8"));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NavigatorError {
    /// Not eight readings.
    #[error("readings: expected 8 sonar readings (d1..d8), got {got}")]
    ReadingCount {
        /// How many were given.
        got: usize,
    },
    /// A reading that is negative, not a number, or beyond the model's sonar range.
    #[error(
        "readings: d{} = {value} {unit} is not a distance from 0 to the model's sonar range {range} {unit} \
         (clamp a longer echo to the range)",
        index + 1
    )]
    Reading {
        /// The 0-based index of the reading (`d1` is 0).
        index: usize,
        /// The reading, in the units it was given in.
        value: f64,
        /// The model's sonar range in those units.
        range: f64,
        /// `cells` or `m`.
        unit: &'static str,
    },
    /// A pose, start or goal outside the frame the navigator was given, or not finite.
    #[error("{what}: {position} is outside the map frame ({width} x {height} cells)")]
    OutsideFrame {
        /// `pose`, `start` or `goal`.
        what: &'static str,
        /// The position as given (cells or metres).
        position: String,
        /// The frame's width in cells.
        width: usize,
        /// The frame's height in cells.
        height: usize,
    },
    /// A position or yaw that is not a finite number.
    #[error("{what}: {value} is not a finite number")]
    NotFinite {
        /// `pose.x`, `pose.yaw`, `goal.y`, ...
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The goal is the start cell: there is nothing to navigate.
    #[error("goal: ({x}, {y}) is the start cell; give a goal elsewhere")]
    GoalAtStart {
        /// The cell's column.
        x: i32,
        /// The cell's row.
        y: i32,
    },
    /// The first pose after a reset is not the start pose given to it.
    #[error("pose: the first pose after reset must be the start pose {start}, got {got}")]
    NotAtStart {
        /// The start pose given to reset.
        start: String,
        /// The pose given to act.
        got: String,
    },
    /// `act` before any `reset`.
    #[error("reset: call reset(start, goal) before act")]
    NotReset,
    /// A metric call on a navigator that has no frame.
    #[error("frame: metres need a map frame (Navigator::with_frame) to turn them into cells")]
    NoFrame,
    /// A model, feature set or sonar range the navigator cannot drive by.
    #[error("{what}: {reason}")]
    Unsupported {
        /// `model`, `features` or `sonar_range`.
        what: &'static str,
        /// Why.
        reason: String,
    },
}

impl NavigatorError {
    /// The argument the error is about: the start of its message.
    pub fn argument(&self) -> &'static str {
        match self {
            NavigatorError::ReadingCount { .. } | NavigatorError::Reading { .. } => "readings",
            NavigatorError::OutsideFrame { what, .. } | NavigatorError::NotFinite { what, .. } => what,
            NavigatorError::GoalAtStart { .. } => "goal",
            NavigatorError::NotAtStart { .. } => "pose",
            NavigatorError::NotReset => "reset",
            NavigatorError::NoFrame => "frame",
            NavigatorError::Unsupported { what, .. } => what,
        }
    }
}
