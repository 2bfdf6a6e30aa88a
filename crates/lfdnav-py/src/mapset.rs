//! `lfdnav.MapSet`: maps with validated routes — loaded from a folder, built from `Map`s, one
//! of the two sets embedded in the module (`validation_maps()`, `training_maps()`), or a map
//! family's set (`family_map_set(name)`, [`lfdnav::families`]).

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use lfdnav::core::robotmap::MapOptions;
use lfdnav::core::routes_file::RouteRecord;
use lfdnav::core::{Length, MapSet, Route, SonarConfig, UnknownCells, World};
use lfdnav::loaded::LoadedSet;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use lfdnav::families::{Family, FamilySettings};
use lfdnav::shipped::ShippedSet;

use crate::errors::{core_err, lib_err};
use crate::map::{cell_of, PyMap};

/// A map set and, built on first use, its [`LoadedSet`] (one [`World`] per map, default sonar
/// model).
#[pyclass(module = "lfdnav._lfdnav", name = "MapSet", frozen)]
#[derive(Debug)]
pub struct PyMapSet {
    /// Maps and routes.
    pub set: Arc<MapSet>,
    /// Where it came from, for `repr`.
    pub origin: String,
    loaded: OnceLock<Arc<LoadedSet>>,
}

impl PyMapSet {
    /// Wraps a set.
    pub fn new(set: MapSet, origin: String) -> Self {
        PyMapSet { set: Arc::new(set), origin, loaded: OnceLock::new() }
    }

    /// The set with its worlds ([`LoadedSet::from_set`], default sonar model), built once, in
    /// parallel, with the interpreter released.
    pub fn loaded(&self, py: Python<'_>) -> PyResult<Arc<LoadedSet>> {
        if let Some(l) = self.loaded.get() {
            return Ok(l.clone());
        }
        let set = (*self.set).clone();
        let built = py.detach(move || LoadedSet::from_set(set, SonarConfig::default())).map_err(lib_err)?;
        Ok(self.loaded.get_or_init(|| Arc::new(built)).clone())
    }

    /// The worlds of the set's maps, in map order: [`PyMapSet::loaded`]'s, shared, for the
    /// simulator and the demonstrations until they hold the [`LoadedSet`] itself.
    pub fn worlds(&self, py: Python<'_>) -> PyResult<Arc<Vec<World>>> {
        Ok(self.loaded(py)?.worlds.clone())
    }

    /// The set with its worlds for sensor model `sonar` (checked): the cached [`PyMapSet::loaded`]
    /// for the default model, otherwise a [`LoadedSet`] built anew (in parallel, interpreter
    /// released).
    pub fn loaded_with(&self, py: Python<'_>, sonar: SonarConfig) -> PyResult<Arc<LoadedSet>> {
        if sonar == SonarConfig::default() {
            return self.loaded(py);
        }
        let set = (*self.set).clone();
        Ok(Arc::new(py.detach(move || LoadedSet::from_set(set, sonar)).map_err(lib_err)?))
    }

    /// The worlds of [`PyMapSet::loaded_with`], shared.
    pub fn worlds_with(&self, py: Python<'_>, sonar: SonarConfig) -> PyResult<Arc<Vec<World>>> {
        Ok(self.loaded_with(py, sonar)?.worlds.clone())
    }

    /// The set with its routes replaced by `routes` (each validated).
    pub fn with_routes(&self, routes: Vec<RouteRecord>) -> PyResult<PyMapSet> {
        if self.set.maps().iter().any(|m| m.robot_radius > 0.0) {
            return Err(PyValueError::new_err(
                "this map set was loaded for a robot with a radius: give the routes to \
                 MapSet.load(dir, routes=FILE, robot_radius=...) so they are checked against it",
            ));
        }
        let maps = self.set.maps().iter().map(|m| (m.name.clone(), (*m.grid).clone())).collect();
        let set = MapSet::from_parts(maps, routes).map_err(core_err)?;
        Ok(PyMapSet::new(set, format!("{} (custom routes)", self.origin)))
    }
}

/// The sensor model with sonar range `sonar_range` (cells; `None` = the default 10), noise-free,
/// checked by the library ([`lfdnav::run::settings::sonar_config`]); a range that is not a positive
/// number is a `ValueError` naming `sonar_range`.
pub fn sonar_config(sonar_range: Option<f32>) -> PyResult<SonarConfig> {
    lfdnav::run::settings::sonar_config(sonar_range).map_err(lib_err)
}

/// A route from Python: `(map_name, (sx, sy), (gx, gy))`.
pub type PyRoute = (String, (i64, i64), (i64, i64));

/// A route record from Python: `(map_name, (sx, sy), (gx, gy))`.
pub fn route_record(t: PyRoute) -> PyResult<RouteRecord> {
    Ok(RouteRecord::new(t.0, Route::new(cell_of(t.1, "start")?, cell_of(t.2, "goal")?)))
}

#[pymethods]
impl PyMapSet {
    /// Loads `dir/routes.csv` (or the routes file `routes`) and the maps it names, for a robot of
    /// radius `robot_radius` (cells as a number, or metres as a string such as `"0.105m"` on maps
    /// with a resolution; 0, the default, is the point robot) with a map_server map's unknown
    /// cells `unknown` (`"blocked"`, the default, or `"free"`). Every episode, demonstration and
    /// evaluation on the set then keeps the robot's centre more than the radius from every
    /// obstacle; starts and goals too close are errors naming the routes file and line.
    #[staticmethod]
    #[pyo3(signature = (dir, routes=None, robot_radius=None, unknown="blocked"))]
    fn load(
        py: Python<'_>,
        dir: PathBuf,
        routes: Option<PathBuf>,
        robot_radius: Option<Bound<'_, PyAny>>,
        unknown: &str,
    ) -> PyResult<Self> {
        let robot_radius = match robot_radius {
            None => Length::Cells(0.0),
            Some(r) => match r.extract::<String>() {
                Ok(text) => {
                    text.parse::<Length>().map_err(|e| PyValueError::new_err(format!("robot_radius: {e}")))?
                }
                Err(_) => Length::Cells(r.extract::<f64>().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(
                        "robot_radius must be a number of cells or a string such as '0.105m'",
                    )
                })?),
            },
        };
        let unknown: UnknownCells = unknown
            .parse()
            .map_err(|e: lfdnav::core::Error| PyValueError::new_err(format!("unknown: {e}")))?;
        let options = MapOptions { robot_radius, unknown };
        let origin = dir.display().to_string();
        let set = py
            .detach(move || match routes {
                Some(r) => MapSet::load_routes_file_with(r, &options),
                None => MapSet::check_folder(&dir).and_then(|()| MapSet::load_with(&dir, &options)),
            })
            .map_err(core_err)?;
        Ok(PyMapSet::new(set, origin))
    }

    /// A set from named maps and routes `[(map_name, (sx, sy), (gx, gy)), ...]`.
    #[staticmethod]
    fn from_maps(maps: Vec<(String, PyRef<'_, PyMap>)>, routes: Vec<PyRoute>) -> PyResult<Self> {
        let maps = maps.into_iter().map(|(n, m)| (n, m.grid.clone())).collect();
        let routes = routes.into_iter().map(route_record).collect::<PyResult<Vec<_>>>()?;
        Ok(PyMapSet::new(MapSet::from_parts(maps, routes).map_err(core_err)?, "<memory>".into()))
    }

    /// Map names, in order.
    #[getter]
    fn map_names(&self) -> Vec<String> {
        self.set.maps().iter().map(|m| m.name.clone()).collect()
    }

    /// Routes as `(map_name, (sx, sy), (gx, gy))`, in order.
    #[getter]
    fn routes(&self) -> Vec<PyRoute> {
        let xy = |c: lfdnav::core::Cell| (c.x as i64, c.y as i64);
        self.set.iter().map(|(m, r)| (m.name.clone(), xy(r.start), xy(r.goal))).collect()
    }

    /// The map called `name`.
    fn map(&self, name: &str) -> PyResult<PyMap> {
        self.set
            .map(name)
            .map(|m| PyMap { grid: (*m.grid).clone() })
            .ok_or_else(|| PyValueError::new_err(format!("no map {name:?} in the set")))
    }

    /// The set with other routes on the same maps.
    fn with_route_list(&self, routes: Vec<PyRoute>) -> PyResult<Self> {
        self.with_routes(routes.into_iter().map(route_record).collect::<PyResult<Vec<_>>>()?)
    }

    fn __len__(&self) -> usize {
        self.set.routes().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "MapSet({:?}: {} maps, {} routes)",
            self.origin,
            self.set.maps().len(),
            self.set.routes().len()
        )
    }
}

/// The paper's validation set embedded in the module: 40 maps, 80 routes.
#[pyfunction]
pub fn validation_maps() -> PyResult<PyMapSet> {
    Ok(PyMapSet::new(ShippedSet::Validation.map_set().map_err(lib_err)?, "validation".into()))
}

/// The shipped training set embedded in the module.
#[pyfunction]
pub fn training_maps() -> PyResult<PyMapSet> {
    Ok(PyMapSet::new(ShippedSet::Train.map_set().map_err(lib_err)?, "train".into()))
}

/// The map set of the family called `name` ([`Family`]: `validation`, `train`, `rooms`, `maze`,
/// `narrow`, `movingai`, `paperN`) with [`FamilySettings::default`], the settings of
/// `lfdnav unseen` and `lfdnav regimes`: exactly the maps and routes those commands measure for
/// it. Built with the interpreter released; an unknown name is a `ValueError` naming `family`.
#[pyfunction]
pub fn family_map_set(py: Python<'_>, name: &str) -> PyResult<PyMapSet> {
    let family: Family = name.parse().map_err(lib_err)?;
    let set = py.detach(move || family.map_set(&FamilySettings::default())).map_err(lib_err)?;
    Ok(PyMapSet::new(set, family.name()))
}

/// The families with a Gymnasium id ([`Family::registered`]), in order: `(name, env_id,
/// description)`, the description that of their maps and routes with the default settings.
#[pyfunction]
pub fn family_catalog() -> Vec<(String, String, String)> {
    let settings = FamilySettings::default();
    Family::registered().into_iter().map(|f| (f.name(), f.env_id(), f.describe(&settings))).collect()
}
