//! `lfdnav.Navigator`: the Rust [`lfdnav::Navigator`] — readings, pose and goal in, the action
//! out, in cells or in metres. Only conversion here; every bad input is a `ValueError` whose
//! message starts with the argument it is about.

use std::path::PathBuf;

use lfdnav::{Cell, Heading, MapFrame, MetricPose, Navigator, NavigatorError, Pose};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::lib_err;
use crate::model::NativeModel;
use crate::sim::sonar_noise_of;

fn nav_err(e: NavigatorError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A grid pose `(x, y, heading)`; errors naming `what` when the heading is not 0..7.
fn grid_pose((x, y, heading): (i32, i32, u8), what: &str) -> PyResult<Pose> {
    let h = Heading::new(heading)
        .ok_or_else(|| PyValueError::new_err(format!("{what}: heading {heading} is not one of 0..7")))?;
    Ok(Pose::new(Cell::new(x, y), h))
}

/// A trained policy driving a robot of your own (see the Rust `lfdnav::Navigator`).
#[pyclass(name = "Navigator", module = "lfdnav._lfdnav")]
pub struct PyNavigator {
    /// Behind a lock: a Python object must be shareable between threads, and the policy's
    /// closure is only `Send`.
    inner: std::sync::Mutex<Navigator<'static>>,
}

impl PyNavigator {
    fn nav(&self) -> std::sync::MutexGuard<'_, Navigator<'static>> {
        self.inner.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

#[pymethods]
impl PyNavigator {
    /// The navigator of the model file `path` (its feature set and sonar range from the file),
    /// or of `model` (a `NativeModel`) with `features` and `sonar_range` (default: what the
    /// model records). With `resolution` (metres per cell), `size` (width, height in cells) and
    /// `origin` (the ROS map origin x, y), poses may be given in metres and every pose must lie
    /// in that frame. `sonar_noise` (a preset or `key=value` pairs) is the noise of the readings
    /// the memory columns are kept for (a belief map unless clean); default: the noise the model
    /// was trained under.
    #[new]
    #[pyo3(signature = (path=None, *, model=None, features=None, sonar_range=None, resolution=None, size=None, origin=(0.0, 0.0), sonar_noise=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        path: Option<PathBuf>,
        model: Option<PyRef<'_, NativeModel>>,
        features: Option<&str>,
        sonar_range: Option<f32>,
        resolution: Option<f64>,
        size: Option<(usize, usize)>,
        origin: (f64, f64),
        sonar_noise: Option<&str>,
    ) -> PyResult<Self> {
        let noise = sonar_noise.map(sonar_noise_of).transpose()?;
        let inner = match (path, model) {
            (Some(path), None) => {
                if features.is_some() || sonar_range.is_some() {
                    return Err(PyValueError::new_err(
                        "features: a model file records its feature set and sonar range; give them only with model=",
                    ));
                }
                Navigator::from_file(&path).map_err(lib_err)?
            }
            (None, Some(m)) => {
                let set = match (features, m.needs) {
                    (Some(f), _) => f.parse().map_err(|e| PyValueError::new_err(format!("features: {e}")))?,
                    (None, Some(n)) => n.features,
                    (None, None) => lfdnav::FeatureSet::Paper,
                };
                let range = sonar_range.or(m.needs.map(|n| n.sonar_range)).unwrap_or(10.0);
                let trained =
                    m.needs.map_or(lfdnav::SonarNoise::CLEAN, |n| lfdnav::model_needs::trained_noise(&n));
                let nav = Navigator::owning((*m.model).clone(), set, range).map_err(lib_err)?;
                nav.with_sonar_noise(trained).map_err(lib_err)?
            }
            _ => return Err(PyValueError::new_err("model: give a model file path or model=, not both")),
        };
        let inner = match noise {
            Some(noise) => inner.with_sonar_noise(noise).map_err(lib_err)?,
            None => inner,
        };
        let inner = match (resolution, size) {
            (Some(r), Some((w, h))) => {
                let frame = MapFrame::new(r, [origin.0, origin.1, 0.0], w, h)
                    .map_err(|e| PyValueError::new_err(format!("resolution: {e}")))?;
                inner.with_frame(frame)
            }
            (None, None) => inner,
            _ => return Err(PyValueError::new_err("size: a map frame needs both resolution= and size=")),
        };
        Ok(PyNavigator { inner: std::sync::Mutex::new(inner) })
    }

    /// The feature set the model reads (`paper`, `full`, ...).
    #[getter]
    fn features(&self) -> String {
        self.nav().features().to_string()
    }

    /// The noise model of the readings the memory columns are kept for (`clean`, a preset, or
    /// `key=value` pairs).
    #[getter]
    fn sonar_noise(&self) -> String {
        self.nav().sonar_noise().to_string()
    }

    /// The model's sonar range in cells.
    #[getter]
    fn sonar_range(&self) -> f32 {
        self.nav().sonar_range()
    }

    /// Starts a trip: `start` = (x, y, heading 0..7) and `goal` = (x, y), in cells.
    fn reset(&mut self, start: (i32, i32, u8), goal: (i32, i32)) -> PyResult<()> {
        let start = grid_pose(start, "start")?;
        self.nav().reset(start, Cell::new(goal.0, goal.1)).map_err(nav_err)
    }

    /// The action index (0..7, `ACTION_NAMES` order) for the 8 `readings` (cells) at `pose`
    /// = (x, y, heading).
    fn act(&mut self, readings: Vec<f32>, pose: (i32, i32, u8)) -> PyResult<usize> {
        let pose = grid_pose(pose, "pose")?;
        self.nav().act(&readings, pose).map(|a| a.index()).map_err(nav_err)
    }

    /// Starts a trip in metres: `start` = (x, y, yaw) in the frame, `goal` = (x, y).
    fn reset_metres(&mut self, start: (f64, f64, f64), goal: (f64, f64)) -> PyResult<()> {
        self.nav().reset_metres(MetricPose::new(start.0, start.1, start.2), goal).map_err(nav_err)
    }

    /// The command for 8 `readings` in metres at `pose` = (x, y, yaw): a dict with `action`
    /// (index), `action_name`, the target `cell` (x, y) and `heading`, and the target `x`, `y`
    /// (metres, the cell's centre) and `yaw` (radians).
    fn act_metres<'py>(
        &mut self,
        py: Python<'py>,
        readings: Vec<f64>,
        pose: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyDict>> {
        let c = self.nav().act_metres(&readings, MetricPose::new(pose.0, pose.1, pose.2)).map_err(nav_err)?;
        let m = c.metric.expect("a navigator with a frame gives metres");
        let d = PyDict::new(py);
        d.set_item("action", c.action.index())?;
        d.set_item("action_name", c.action.name())?;
        d.set_item("cell", (c.target.cell.x, c.target.cell.y))?;
        d.set_item("heading", c.target.heading.index())?;
        d.set_item("x", m.x)?;
        d.set_item("y", m.y)?;
        d.set_item("yaw", m.yaw)?;
        Ok(d)
    }

    /// The observation of the last tick: `d1..d8, gr, dg, dr` (DG from the readings).
    fn observation(&self) -> Vec<f32> {
        self.nav().observation().0.to_vec()
    }
}
