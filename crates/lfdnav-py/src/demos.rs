//! `lfdnav.demos`: a teacher's demonstrations on a map set as numpy arrays — the rows of the
//! `lfdnav demos` command for the same options.
//!
//! The collection options are those of [`DemoOptions`], passed from Python by field name and
//! filled in from [`DemoOptions::default`] (the command line's defaults), so an option added to
//! or removed from the core crate needs no change here.

use lfdnav::core::demos::DemoOptions;
use lfdnav::core::memory::FeatureSet;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use crate::errors::lib_err;
use crate::interrupt::run_interruptible;
use crate::mapset::{sonar_config, PyMapSet};

/// A Python number or bool as JSON (for serde), or `None` for any other type.
fn json_of(value: &Bound<'_, PyAny>) -> Option<serde_json::Value> {
    if value.is_instance_of::<PyString>() {
        return value.extract::<String>().ok().map(serde_json::Value::String);
    }
    if value.is_instance_of::<PyBool>() {
        return value.extract::<bool>().ok().map(serde_json::Value::Bool);
    }
    if value.is_instance_of::<PyInt>() {
        if let Ok(v) = value.extract::<u64>() {
            return Some(v.into());
        }
        return value.extract::<i64>().ok().map(Into::into);
    }
    if value.is_instance_of::<PyFloat>() {
        return value
            .extract::<f64>()
            .ok()
            .and_then(serde_json::Number::from_f64)
            .map(serde_json::Value::Number);
    }
    None
}

/// Every field of `options` by name, as JSON: its serialisation, with the fields that are
/// written only away from their defaults (so that files from before them read the same) added.
fn every_field(options: &DemoOptions) -> PyResult<serde_json::Map<String, serde_json::Value>> {
    let json = |e: serde_json::Error| PyValueError::new_err(e.to_string());
    let serde_json::Value::Object(mut fields) = serde_json::to_value(options).map_err(json)? else {
        return Err(PyValueError::new_err("DemoOptions is not a struct"));
    };
    for (name, value) in [
        ("sonar_noise", serde_json::to_value(options.sonar_noise).map_err(json)?),
        ("goal_sight", serde_json::to_value(options.goal_sight).map_err(json)?),
    ] {
        fields.entry(name).or_insert(value);
    }
    Ok(fields)
}

/// [`DemoOptions::default`] with the fields named in `given` replaced; an unknown name or a value
/// of the wrong type or range is a `ValueError` naming the option.
pub fn demo_options(given: Option<&Bound<'_, PyDict>>) -> PyResult<DemoOptions> {
    let mut fields = every_field(&DemoOptions::default())?;
    let known: Vec<String> = fields.keys().cloned().collect();
    for (key, value) in given.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        if !known.contains(&key) {
            return Err(PyValueError::new_err(format!(
                "unknown demonstration option {key:?}; the options are {}",
                known.join(", ")
            )));
        }
        let bad = |why: String| PyValueError::new_err(format!("demonstration option {key}={value}: {why}"));
        let json = json_of(&value).ok_or_else(|| bad("not a number or a name".into()))?;
        // Check the one field alone, so that an error names it.
        let mut one = fields.clone();
        one.insert(key.clone(), json.clone());
        serde_json::from_value::<DemoOptions>(serde_json::Value::Object(one))
            .map_err(|e| bad(e.to_string()))?;
        fields.insert(key, json);
    }
    let options: DemoOptions = serde_json::from_value(serde_json::Value::Object(fields))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(options)
}

/// The column names of feature set `features` (`"paper"`, `"sensed"`, ...), in row order.
#[pyfunction]
pub fn feature_names(features: &str) -> PyResult<Vec<&'static str>> {
    let set = features.parse::<FeatureSet>().map_err(|e| PyValueError::new_err(format!("features: {e}")))?;
    Ok(set.names().to_vec())
}

/// The demonstration options and their defaults (those of `lfdnav demos`), by name: the
/// keyword defaults of `lfdnav.demos`.
#[pyfunction]
pub fn demo_option_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in every_field(&DemoOptions::default())? {
        match v {
            serde_json::Value::Bool(b) => d.set_item(k, b)?,
            serde_json::Value::Number(n) if n.is_u64() => d.set_item(k, n.as_u64())?,
            serde_json::Value::Number(n) if n.is_i64() => d.set_item(k, n.as_i64())?,
            serde_json::Value::Number(n) => d.set_item(k, n.as_f64())?,
            serde_json::Value::String(name) => d.set_item(k, name)?,
            other => d.set_item(k, other.to_string())?,
        }
    }
    Ok(d)
}

/// Native part of `lfdnav.demos`: `(X float32 (n, k), y int64 (n,), map index int64 (n,),
/// route-within-map int64 (n,), step int64 (n,))`, `k` the width of the feature set `features`
/// (11 for `paper` to 38 for `full`), for the demonstration options `options` (field name →
/// value, see [`demo_options`]) and sonar range `sonar_range`.
#[pyfunction]
#[pyo3(signature = (maps, options=None, sonar_range=None, features="paper"))]
#[allow(clippy::type_complexity)]
pub fn demos_arrays<'py>(
    py: Python<'py>,
    maps: &PyMapSet,
    options: Option<&Bound<'py, PyDict>>,
    sonar_range: Option<f32>,
    features: &str,
) -> PyResult<(
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
)> {
    let options = demo_options(options)?;
    let features =
        features.parse::<FeatureSet>().map_err(|e| PyValueError::new_err(format!("features: {e}")))?;
    let loaded = maps.loaded_with(py, sonar_config(sonar_range)?)?;
    let (x, y, m, r, s) = run_interruptible(py, move || {
        let rows = loaded.demonstrations(&options)?;
        let set = &loaded.set;
        let index: std::collections::HashMap<&str, i64> =
            set.maps().iter().enumerate().map(|(i, m)| (m.name.as_str(), i as i64)).collect();
        let mut x = Vec::with_capacity(rows.len() * features.len());
        for row in &rows {
            let memory = row.memory.ok_or_else(|| {
                lfdnav::core::Error::Invalid(format!(
                    "map {} route {}: a row without memory",
                    row.map, row.route
                ))
            })?;
            features.extend_row(&row.features, memory, &mut x);
        }
        let y: Vec<i64> = rows.iter().map(|r| r.label.index() as i64).collect();
        let m: Vec<i64> = rows.iter().map(|r| index[r.map.as_str()]).collect();
        let rt: Vec<i64> = rows.iter().map(|r| r.route as i64).collect();
        let st: Vec<i64> = rows.iter().map(|r| r.step as i64).collect();
        Ok::<_, lfdnav::Error>((x, y, m, rt, st))
    })?
    .map_err(lib_err)?;
    let n = y.len();
    let x = PyArray1::from_vec(py, x).reshape([n, features.len()])?;
    Ok((
        x,
        PyArray1::from_vec(py, y),
        PyArray1::from_vec(py, m),
        PyArray1::from_vec(py, r),
        PyArray1::from_vec(py, s),
    ))
}
