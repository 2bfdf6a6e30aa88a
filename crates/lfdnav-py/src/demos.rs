//! `lfdnav.demos`: the expert's demonstrations on a map set as numpy arrays.

use lfdnav_core::demos::{expert_demonstrations, DemoRow, DemoSource};
use lfdnav_core::{MapSet, Route, World};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors::core_err;
use crate::interrupt::run_interruptible;
use crate::mapset::PyMapSet;

/// Every route's demonstration, rows grouped by map (set order), then route, then step — the
/// order of the `lfdnav demos` command's CSV.
///
/// ```
/// use lfdnav_core::routes::RouteRecord;
/// use lfdnav_core::{Action, Cell, MapSet, OccupancyGrid, Route, SonarConfig, World};
/// let r = |gx| RouteRecord::new("open", Route::new(Cell::new(0, 0), Cell::new(gx, 0)));
/// let set = MapSet::from_parts(vec![("open".into(), OccupancyGrid::new(8, 8))], vec![r(5), r(3)]).unwrap();
/// let worlds = [World::new((*set.maps()[0].grid).clone(), SonarConfig::default()).unwrap()];
/// let rows = _lfdnav::demos::demo_rows(&set, &worlds).unwrap();
/// assert_eq!(rows.len(), 5 + 3);
/// assert!(rows.iter().all(|row| row.action == Action::Forward));
/// assert_eq!((rows[5].route, rows[5].step), (1, 0));
/// ```
pub fn demo_rows(set: &MapSet, worlds: &[World]) -> lfdnav_core::Result<Vec<DemoRow>> {
    let per_map: Vec<Vec<Route>> = (0..set.maps().len())
        .map(|m| set.routes().iter().filter(|r| r.map == m).map(|r| r.route).collect())
        .collect();
    let sources: Vec<DemoSource<'_>> = set
        .maps()
        .iter()
        .zip(worlds)
        .zip(&per_map)
        .map(|((m, w), routes)| DemoSource { map: &m.name, world: w, routes })
        .collect();
    expert_demonstrations(&sources)
}

/// Native part of `lfdnav.demos`: `(X float32 (n, 11), y int64 (n,), map index int64 (n,),
/// route-within-map int64 (n,), step int64 (n,))`.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn demos_arrays<'py>(
    py: Python<'py>,
    maps: &PyMapSet,
) -> PyResult<(
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
)> {
    let set = maps.set.clone();
    let worlds = maps.worlds(py)?;
    let (x, y, m, r, s) = run_interruptible(py, move || {
        let rows = demo_rows(&set, &worlds)?;
        let index: std::collections::HashMap<&str, i64> =
            set.maps().iter().enumerate().map(|(i, m)| (m.name.as_str(), i as i64)).collect();
        let mut x = Vec::with_capacity(rows.len() * 11);
        for row in &rows {
            x.extend_from_slice(&row.features);
        }
        let y: Vec<i64> = rows.iter().map(|r| r.action.index() as i64).collect();
        let m: Vec<i64> = rows.iter().map(|r| index[r.map.as_str()]).collect();
        let rt: Vec<i64> = rows.iter().map(|r| r.route as i64).collect();
        let st: Vec<i64> = rows.iter().map(|r| r.step as i64).collect();
        Ok::<_, lfdnav_core::Error>((x, y, m, rt, st))
    })?
    .map_err(core_err)?;
    let n = y.len();
    let x = PyArray1::from_vec(py, x).reshape([n, 11])?;
    Ok((
        x,
        PyArray1::from_vec(py, y),
        PyArray1::from_vec(py, m),
        PyArray1::from_vec(py, r),
        PyArray1::from_vec(py, s),
    ))
}
