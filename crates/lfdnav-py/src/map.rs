//! `lfdnav.Map` (an occupancy grid) and `lfdnav.astar`.

use std::path::PathBuf;

use lfdnav::core::generate::{generate, Category, GeneratorConfig};
use lfdnav::core::paper_maps::VALIDATION_ROUTES;
use lfdnav::core::{Cell, OccupancyGrid};
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::core_err;

/// An occupancy grid: `width × height` cells, `True` = obstacle; `(x, y)` = (column, row).
#[pyclass(module = "lfdnav._lfdnav", name = "Map", frozen, eq)]
#[derive(Debug, PartialEq)]
pub struct PyMap {
    /// The grid.
    pub grid: OccupancyGrid,
}

/// A cell from a Python `(x, y)` pair.
pub fn cell_of(xy: (i64, i64), what: &str) -> PyResult<Cell> {
    let conv = |v: i64| {
        i32::try_from(v).map_err(|_| PyValueError::new_err(format!("{what}: {v} is not a cell coordinate")))
    };
    Ok(Cell::new(conv(xy.0)?, conv(xy.1)?))
}

#[pymethods]
impl PyMap {
    /// An empty (obstacle-free) map of `width × height` cells.
    #[new]
    fn new(width: usize, height: usize) -> PyResult<Self> {
        OccupancyGrid::check_size(width, height).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyMap { grid: OccupancyGrid::new(width, height) })
    }

    /// Loads a map, choosing the format by extension (`.png`, `.map`, `.yaml`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| lfdnav::core::load_map(&path)).map(|grid| PyMap { grid }).map_err(core_err)
    }

    /// Reads a PNG (a pixel darker than mid-grey is an obstacle).
    #[staticmethod]
    fn from_png(path: PathBuf) -> PyResult<Self> {
        lfdnav::core::io::png::read_png(&path).map(|grid| PyMap { grid }).map_err(core_err)
    }

    /// Reads a MovingAI `.map` file.
    #[staticmethod]
    fn from_movingai(path: PathBuf) -> PyResult<Self> {
        lfdnav::core::io::movingai::read_map(&path).map(|grid| PyMap { grid }).map_err(core_err)
    }

    /// Reads a ROS `map_server` YAML file and the image it names (unknown cells blocked).
    #[staticmethod]
    fn from_ros(path: PathBuf) -> PyResult<Self> {
        lfdnav::core::io::ros::read_ros_map(&path).map(|m| PyMap { grid: m.grid }).map_err(core_err)
    }

    /// A seeded 53×53 map of `category` (`easy`, `medium`, `hard`, `empty`, `rooms`, `maze`), the
    /// ends of the validation routes kept clear.
    #[staticmethod]
    #[pyo3(signature = (category, seed=0))]
    fn generate(category: &str, seed: u64) -> PyResult<Self> {
        let cat: Category = category.parse().map_err(core_err)?;
        let ends: Vec<Cell> = VALIDATION_ROUTES.iter().flat_map(|&(s, g)| [s, g]).collect();
        generate(cat, &GeneratorConfig::default(), &ends, seed).map(|grid| PyMap { grid }).map_err(core_err)
    }

    /// A map from a 2-D array of shape `(height, width)`; nonzero / `True` = obstacle.
    #[staticmethod]
    fn from_numpy(array: &Bound<'_, PyAny>) -> PyResult<Self> {
        let np = array.py().import("numpy")?;
        let arr = np.call_method1("asarray", (array,))?;
        let ndim: usize = arr.getattr("ndim")?.extract()?;
        if ndim != 2 {
            return Err(PyValueError::new_err(format!(
                "a map array must be 2-D (height, width), not {ndim}-D"
            )));
        }
        let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(PyTypeError::new_err(format!(
                "a map array must be boolean or numeric, not dtype kind {kind:?}"
            )));
        }
        // The size is checked against the cell limit before anything is copied, as the file
        // readers check theirs before they allocate.
        let (h, w): (usize, usize) = arr.getattr("shape")?.extract()?;
        OccupancyGrid::check_size(w, h).map_err(core_err)?;
        let b = arr.call_method1("astype", ("bool",))?.call_method1("astype", ("uint8",))?;
        let b: PyReadonlyArray2<'_, u8> = b.extract()?;
        let cells: Vec<bool> = b.as_array().iter().map(|&v| v != 0).collect();
        OccupancyGrid::from_cells(w, h, cells).map(|grid| PyMap { grid }).map_err(core_err)
    }

    /// The cells as a `bool` array of shape `(height, width)`, `True` = obstacle.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let (w, h) = (self.grid.width(), self.grid.height());
        let flat = numpy::PyArray1::from_slice(py, self.grid.cells());
        flat.reshape([h, w])
    }

    /// Writes the map (format by extension).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        lfdnav::core::write_map(&path, &self.grid).map_err(core_err)
    }

    /// `(height, width)`, as numpy does.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.grid.height(), self.grid.width())
    }

    /// Number of columns.
    #[getter]
    fn width(&self) -> usize {
        self.grid.width()
    }

    /// Number of rows.
    #[getter]
    fn height(&self) -> usize {
        self.grid.height()
    }

    /// Whether `(x, y)` is an obstacle (outside the map counts as one).
    fn is_blocked(&self, x: i64, y: i64) -> PyResult<bool> {
        Ok(self.grid.is_blocked(cell_of((x, y), "cell")?))
    }

    /// Number of obstacle cells.
    fn blocked_count(&self) -> usize {
        self.grid.blocked_count()
    }

    fn __repr__(&self) -> String {
        format!(
            "Map(width={}, height={}, blocked={})",
            self.grid.width(),
            self.grid.height(),
            self.grid.blocked_count()
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let ctor = py.import("lfdnav._lfdnav")?.getattr("Map")?.getattr("from_numpy")?;
        let args = PyTuple::new(py, [self.to_numpy(py)?.into_any()])?;
        PyTuple::new(py, [ctor, args.into_any()])
    }
}

/// A path as Python sees it: `(x, y)` cells and the length.
pub type PyPath = (Vec<(i32, i32)>, f64);

/// An optimal 8-connected path from `start` to `goal` (no corner cutting, cost 1 / √2):
/// `(cells, length)` with the cells as `(x, y)` pairs, start and goal included; `None` when the
/// goal cannot be reached. Errors when either end is outside the map or an obstacle.
#[pyfunction]
pub fn astar(map: &PyMap, start: (i64, i64), goal: (i64, i64)) -> PyResult<Option<PyPath>> {
    let (s, g) = (cell_of(start, "start")?, cell_of(goal, "goal")?);
    for (c, what) in [(s, "start"), (g, "goal")] {
        if !map.grid.contains(c) {
            return Err(core_err(lfdnav::core::Error::OutOfBounds {
                x: c.x as i64,
                y: c.y as i64,
                width: map.grid.width(),
                height: map.grid.height(),
            }));
        }
        if map.grid.is_blocked(c) {
            return Err(PyValueError::new_err(format!("{what} ({}, {}) is an obstacle", c.x, c.y)));
        }
    }
    Ok(lfdnav::core::astar(&map.grid, s, g).map(|p| (p.cells.iter().map(|c| (c.x, c.y)).collect(), p.length)))
}
