//! Units a robot speaks: [`MetricPose`] (metres and radians in a map's frame, the frame of
//! [`MapFrame`], as the ROS map loader reads it) and [`Command`] (the action with the cell and
//! heading it leads to, in both units).

use super::error::NavigatorError;
use lfdnav_core::{Action, Cell, Heading, MapFrame, Pose};

/// A pose in a map's frame: position in metres, yaw in radians counter-clockwise from the
/// frame's +x axis (ROS's convention; with the frame's +y up the map image, it is the grid's
/// counter-clockwise too).
///
/// ```
/// use lfdnav::MetricPose;
/// let p = MetricPose::new(1.25, 0.75, std::f64::consts::FRAC_PI_2);
/// assert_eq!((p.x, p.y), (1.25, 0.75));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricPose {
    /// Metres along the frame's x axis.
    pub x: f64,
    /// Metres along the frame's y axis.
    pub y: f64,
    /// Radians counter-clockwise from the x axis.
    pub yaw: f64,
}

impl MetricPose {
    /// The pose at `(x, y)` facing `yaw`.
    pub const fn new(x: f64, y: f64, yaw: f64) -> Self {
        MetricPose { x, y, yaw }
    }

    /// The grid pose: the cell holding `(x, y)` in `frame` and the heading nearest to the yaw.
    /// Errors (naming `what`) when a number is not finite or the point lies outside the frame.
    ///
    /// ```
    /// use lfdnav::{Cell, Heading, MapFrame, MetricPose, Pose};
    /// let frame = MapFrame::new(0.5, [0.0, 0.0, 0.0], 10, 10)?;
    /// let p = MetricPose::new(1.3, 4.6, 0.2).to_grid(&frame, "pose")?;
    /// assert_eq!(p, Pose::new(Cell::new(2, 0), Heading::new(0).unwrap()));
    /// assert!(MetricPose::new(6.0, 1.0, 0.0).to_grid(&frame, "pose").is_err());
    /// # Ok::<(), lfdnav::Error>(())
    /// ```
    pub fn to_grid(&self, frame: &MapFrame, what: &'static str) -> Result<Pose, NavigatorError> {
        let heading = Heading::nearest(self.yaw)
            .ok_or(NavigatorError::NotFinite { what: yaw_name(what), value: self.yaw })?;
        Ok(Pose::new(point_to_cell(frame, self.x, self.y, what)?, heading))
    }

    /// The metric pose of a grid pose: the centre of its cell, the yaw of its heading.
    ///
    /// ```
    /// use lfdnav::{Cell, Heading, MapFrame, MetricPose, Pose};
    /// let frame = MapFrame::new(0.5, [0.0, 0.0, 0.0], 10, 10)?;
    /// let m = MetricPose::of(&frame, Pose::new(Cell::new(2, 0), Heading::new(2).unwrap()));
    /// assert_eq!(m, MetricPose::new(1.25, 4.75, std::f64::consts::FRAC_PI_2));
    /// # Ok::<(), lfdnav::Error>(())
    /// ```
    pub fn of(frame: &MapFrame, pose: Pose) -> Self {
        let (x, y) = frame.to_metres(pose.cell);
        MetricPose { x, y, yaw: pose.heading.angle() }
    }
}

/// The name of the yaw of the pose argument `what`.
fn yaw_name(what: &'static str) -> &'static str {
    match what {
        "start" => "start.yaw",
        _ => "pose.yaw",
    }
}

/// The cell of the frame point `(x, y)`; errors naming `what` when it is not finite or outside.
pub(super) fn point_to_cell(
    frame: &MapFrame,
    x: f64,
    y: f64,
    what: &'static str,
) -> Result<Cell, NavigatorError> {
    let cell = frame
        .to_cell(x, y)
        .ok_or(NavigatorError::NotFinite { what, value: if x.is_finite() { y } else { x } })?;
    check_cell(frame, cell, what, || format!("({x} m, {y} m)"))?;
    Ok(cell)
}

/// Errors naming `what` (its position written by `shown`) when `cell` lies outside `frame`.
pub(super) fn check_cell(
    frame: &MapFrame,
    cell: Cell,
    what: &'static str,
    shown: impl FnOnce() -> String,
) -> Result<(), NavigatorError> {
    let inside =
        cell.x >= 0 && cell.y >= 0 && (cell.x as usize) < frame.width() && (cell.y as usize) < frame.height();
    if inside {
        Ok(())
    } else {
        Err(NavigatorError::OutsideFrame {
            what,
            position: shown(),
            width: frame.width(),
            height: frame.height(),
        })
    }
}

/// What the robot should do next: the action, and where it leads when the step is taken — the
/// target cell and heading, and the same in the map frame (the target cell's centre in metres,
/// the heading's yaw in radians) for a controller to follow; the metric half is `None` on a
/// navigator without a frame.
///
/// ```
/// use lfdnav::{Action, Cell, Command, Heading, MapFrame, Pose};
/// let frame = MapFrame::new(0.1, [0.0, 0.0, 0.0], 20, 20)?;
/// let here = Pose::new(Cell::new(5, 5), Heading::new(0).unwrap());
/// let c = Command::new(Action::Left45, here, Some(&frame));
/// assert_eq!(c.target, Pose::new(Cell::new(6, 4), Heading::new(1).unwrap()));
/// let m = c.metric.unwrap();
/// assert!((m.x - 0.65).abs() < 1e-9 && (m.y - 1.55).abs() < 1e-9);
/// assert_eq!(m.yaw, std::f64::consts::FRAC_PI_4);
/// # Ok::<(), lfdnav::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Command {
    /// The action chosen.
    pub action: Action,
    /// The cell and heading the action leads to ([`Pose::after`]).
    pub target: Pose,
    /// `target` in the map frame: its cell's centre and its heading's yaw.
    pub metric: Option<MetricPose>,
}

impl Command {
    /// The command of `action` taken at `pose`, in metres too when a frame is given.
    pub fn new(action: Action, pose: Pose, frame: Option<&MapFrame>) -> Self {
        let target = pose.after(action);
        Command { action, target, metric: frame.map(|f| MetricPose::of(f, target)) }
    }
}
