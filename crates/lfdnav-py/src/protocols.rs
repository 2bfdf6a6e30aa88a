//! `lfdnav.reproduce`, `lfdnav.dagger`, `lfdnav.robustness`, `lfdnav.unseen`: the library's
//! protocols ([`lfdnav::experiments`]) with the command's settings as keyword arguments.
//!
//! The Python layer passes the keyword arguments as one JSON object; each key is read into the
//! protocol's config struct on its own first (so an unknown name or a value of the wrong type is
//! an error naming that argument), then all of them together. `robustness` and `unseen` take
//! the DAgger training settings flat, as their command does: a key that is not one of the
//! protocol's own fields goes to its `train` config. The run happens on a worker thread with the
//! interpreter released ([`crate::interrupt`]); the results come back as the JSON the command
//! prints with `--json`, the fitted models as [`NativeModel`]s.

use lfdnav::experiments::dagger::{dagger, DaggerProtocol};
use lfdnav::experiments::regimes::{regimes, RegimesProtocol};
use lfdnav::experiments::regimes_seeds::regimes_seeds;
use lfdnav::experiments::reproduce::{reproduce, ReproduceProtocol, ReproduceRun, ReproduceSets};
use lfdnav::experiments::reproduce_into::{reproduce_into, RunOutputs, RunWriter};
use lfdnav::experiments::robustness::{robustness, RobustnessProtocol};
use lfdnav::experiments::robustness_seeds::robustness_seeds;
use lfdnav::experiments::seeds::{summary_csv, SeedsSummary};
use lfdnav::experiments::unseen::{unseen, UnseenProtocol};
use lfdnav::experiments::NoProgress;
use lfdnav::model_needs::ModelNeeds;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};

use crate::errors::lib_err;
use crate::interrupt::{run_interruptible, run_interruptible_with, Worker};
use crate::model::NativeModel;

/// The key of the nested training settings of `robustness` and `unseen`.
const TRAIN: &str = "train";

/// The field names of a config struct (the keys of its default, serialised), sorted.
fn field_names<P: Serialize + Default>() -> Vec<String> {
    defaults_of::<P>().keys().cloned().collect()
}

/// The defaults of a config struct as a JSON object (keys sorted). Written as text and read
/// back, so an `f32` default is its shortest decimal (`0.05`), not its widening to `f64`.
fn defaults_of<P: Serialize + Default>() -> Map<String, Value> {
    serde_json::to_string(&P::default()).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or_default()
}

/// A keyword argument that cannot be used, and which Python exception it becomes.
#[derive(Debug, Clone, PartialEq)]
enum ArgError {
    /// An unknown name or a value of the wrong type: `TypeError`.
    Type(String),
    /// A value of the right type that is out of range: `ValueError`.
    Value(String),
}

impl From<ArgError> for PyErr {
    fn from(e: ArgError) -> PyErr {
        match e {
            ArgError::Type(m) => PyTypeError::new_err(m),
            ArgError::Value(m) => PyValueError::new_err(m),
        }
    }
}

/// A serde error of argument `key` of `func`: a type error for a value of the wrong type, a value
/// error otherwise.
fn bad_value(func: &str, key: &str, e: &serde_json::Error) -> ArgError {
    let message = format!("{func}(): argument {key}: {e}");
    if e.to_string().starts_with("invalid type") {
        ArgError::Type(message)
    } else {
        ArgError::Value(message)
    }
}

/// The error of an unknown keyword argument.
fn unknown(func: &str, key: &str) -> ArgError {
    ArgError::Type(format!("{func}() got an unexpected keyword argument '{key}'"))
}

/// Reads `kwargs` into `P`: each key alone first (an unknown key or a bad value is an error
/// naming it), then all together (missing keys keep `P`'s defaults).
fn read_config<P: DeserializeOwned + Serialize + Default>(
    func: &str,
    kwargs: Map<String, Value>,
) -> Result<P, ArgError> {
    let names = field_names::<P>();
    for (key, value) in &kwargs {
        if !names.iter().any(|n| n == key) {
            return Err(unknown(func, key));
        }
        let mut one = Map::new();
        one.insert(key.clone(), value.clone());
        serde_json::from_value::<P>(Value::Object(one)).map_err(|e| bad_value(func, key, &e))?;
    }
    serde_json::from_value(Value::Object(kwargs)).map_err(|e| ArgError::Value(format!("{func}(): {e}")))
}

/// Reads flat `kwargs` into a protocol `P` whose DAgger settings nest under `train`: the keys of
/// `P`'s own fields (but `train`) stay, the others are read into `train`'s [`DaggerProtocol`].
fn read_nested<P: DeserializeOwned + Serialize + Default>(
    func: &str,
    kwargs: Map<String, Value>,
) -> Result<P, ArgError> {
    let own: Vec<String> = field_names::<P>().into_iter().filter(|n| n != TRAIN).collect();
    let mut top = Map::new();
    let mut train = Map::new();
    for (key, value) in kwargs {
        if key == TRAIN {
            return Err(unknown(func, &key));
        } else if own.contains(&key) {
            top.insert(key, value);
        } else {
            train.insert(key, value);
        }
    }
    let train: DaggerProtocol = read_config(func, train)?;
    read_config::<P>(func, top.clone())?;
    let train = serde_json::to_value(train).map_err(|e| ArgError::Value(format!("{func}(): {e}")))?;
    top.insert(TRAIN.into(), train);
    serde_json::from_value(Value::Object(top)).map_err(|e| ArgError::Value(format!("{func}(): {e}")))
}

/// The keyword arguments from their JSON text (an object).
fn kwargs_of(func: &str, kwargs_json: &str) -> Result<Map<String, Value>, ArgError> {
    match serde_json::from_str(kwargs_json) {
        Ok(Value::Object(m)) => Ok(m),
        Ok(_) => Err(ArgError::Type(format!("{func}(): the settings must be keyword arguments"))),
        Err(e) => Err(ArgError::Type(format!("{func}(): settings that are not JSON values: {e}"))),
    }
}

fn json_err(e: serde_json::Error) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!("cannot write the results as JSON: {e}"))
}

/// The defaults of protocol `name` (`reproduce`, `dagger`, `robustness`, `unseen`) as the JSON
/// object of its keyword arguments (flat: `robustness` and `unseen` list the training settings
/// beside their own).
#[pyfunction]
pub fn protocol_defaults(name: &str) -> PyResult<String> {
    Ok(defaults_json(name)?)
}

/// [`protocol_defaults`] as a Rust result.
fn defaults_json(name: &str) -> Result<String, ArgError> {
    let flat = |mut own: Map<String, Value>| {
        own.remove(TRAIN);
        own.extend(defaults_of::<DaggerProtocol>());
        own
    };
    let m = match name {
        "reproduce" => defaults_of::<ReproduceProtocol>(),
        "dagger" => defaults_of::<DaggerProtocol>(),
        "robustness" => flat(defaults_of::<RobustnessProtocol>()),
        "unseen" => flat(defaults_of::<UnseenProtocol>()),
        "regimes" => defaults_of::<RegimesProtocol>(),
        _ => return Err(ArgError::Value(format!("no protocol {name:?}"))),
    };
    serde_json::to_string(&m).map_err(|e| ArgError::Value(e.to_string()))
}

fn native(model: lfdnav::ml::persist::Model, needs: ModelNeeds) -> NativeModel {
    NativeModel::new(model, Some(needs))
}

/// `lfdnav reproduce`: returns the `results.json` record (JSON text, what `--json` prints) and
/// the 26 fitted models as `(spec, model)` in the paper's order.
#[pyfunction]
pub fn reproduce_native(py: Python<'_>, kwargs_json: &str) -> PyResult<(String, Vec<(String, NativeModel)>)> {
    let p: ReproduceProtocol = read_config("reproduce", kwargs_of("reproduce", kwargs_json)?)?;
    let p = p.check().map_err(lib_err)?;
    let needs = ModelNeeds::new(&p.sonar(), lfdnav::experiments::reproduce::FEATURES);
    let run = run_interruptible(py, move || reproduce(&p, &NoProgress))?.map_err(lib_err)?;
    let json = serde_json::to_string(&run.results).map_err(json_err)?;
    let models = run.trained.into_iter().map(|t| (t.spec.to_string(), native(t.model, needs))).collect();
    Ok((json, models))
}

/// The summary over seeds of `reproduce` runs, as `lfdnav reproduce --seeds` writes it: from the
/// runs' `results.json` records (a JSON list), returns `summary.json` and `summary.csv` (text).
#[pyfunction]
pub fn summarize_native(results_json: &str) -> PyResult<(String, String)> {
    let runs: Vec<lfdnav::report::Results> = serde_json::from_str(results_json)
        .map_err(|e| PyValueError::new_err(format!("summarize(): not a list of reproduce results: {e}")))?;
    let summary = SeedsSummary::of(&runs).map_err(|e| PyValueError::new_err(format!("summarize(): {e}")))?;
    let json = serde_json::to_string(&summary).map_err(json_err)?;
    Ok((json, summary_csv(&summary)))
}

/// The keyword arguments `reproduce_seeds` takes positionally or on their own, not as settings.
const SEEDS_OWN: [&str; 2] = ["seed", "seeds"];

/// What `lfdnav.reproduce_seeds` adds to the library's files: nothing but the call's text in
/// `results.md`; it stops a run that was interrupted before its next seed is recorded.
struct PyRun<'a> {
    /// The call, as `results.md` heads it.
    call: String,
    worker: &'a Worker,
}

impl RunWriter for PyRun<'_> {
    fn command(&self) -> String {
        self.call.clone()
    }

    fn seed_files(&mut self, _: &std::path::Path, _: &ReproduceSets, _: &ReproduceRun) -> lfdnav::Result<()> {
        if self.worker.stopped() {
            return Err(lfdnav::Error::invalid("interrupted"));
        }
        Ok(())
    }
}

/// The call `lfdnav.reproduce_seeds(seeds, out, resume=..., **kwargs)` as Python would spell it.
fn call_text(seeds: &[u64], out: &std::path::Path, resume: bool, kwargs: &Map<String, Value>) -> String {
    let mut text = format!("lfdnav.reproduce_seeds({seeds:?}, {:?}", out.display().to_string());
    if resume {
        text.push_str(", resume=True");
    }
    for (k, v) in kwargs {
        let v = match v {
            Value::Bool(true) => "True".to_string(),
            Value::Bool(false) => "False".to_string(),
            Value::Null => "None".to_string(),
            v => v.to_string(),
        };
        text.push_str(&format!(", {k}={v}"));
    }
    text.push(')');
    text
}

/// `lfdnav.reproduce_seeds`: the pipeline once per seed of `seeds` with a journal beside `out`
/// (continued with `resume`), each progress line handed to `on_note`. Returns `summary.json`
/// (JSON text), `summary.csv`, each seed's `results.json` record (JSON text, in the order of
/// `seeds`) and the seeds reused from the journal.
#[pyfunction]
pub fn reproduce_seeds_native(
    py: Python<'_>,
    seeds: Vec<u64>,
    out: std::path::PathBuf,
    resume: bool,
    kwargs_json: &str,
    on_note: Bound<'_, PyAny>,
) -> PyResult<(String, String, Vec<String>, Vec<u64>)> {
    const FUNC: &str = "reproduce_seeds";
    let kwargs = kwargs_of(FUNC, kwargs_json)?;
    if let Some(k) = kwargs.keys().find(|k| SEEDS_OWN.contains(&k.as_str())) {
        return Err(unknown(FUNC, k).into());
    }
    lfdnav::experiments::seeds::check_seeds(&seeds).map_err(lib_err)?;
    let call = call_text(&seeds, &out, resume, &kwargs);
    let mut p: ReproduceProtocol = read_config(FUNC, kwargs)?;
    p.seeds = seeds;
    let mut note = |_: Python<'_>, line: String| on_note.call1((line,)).map(|_| ());
    let run = run_interruptible_with(py, &mut note, move |worker| {
        let outputs = RunOutputs { out: &out, resume, save_models: None };
        reproduce_into(&p.check()?, &outputs, &mut PyRun { call, worker }, worker)
    })?
    .map_err(lib_err)?;
    let (summary, records, reused) = (run.summary, run.records, run.reused);
    let records =
        records.iter().map(serde_json::to_string).collect::<Result<Vec<_>, _>>().map_err(json_err)?;
    let json = serde_json::to_string(&summary).map_err(json_err)?;
    Ok((json, summary_csv(&summary), records, reused))
}

/// The seeds of `lfdnav reproduce --seeds`: `N`, `A..B` or `A..=B` (the library's rule).
#[pyfunction]
pub fn parse_seeds_native(text: &str) -> PyResult<Vec<u64>> {
    lfdnav::experiments::seeds::parse_seeds(text).map_err(lib_err)
}

/// `lfdnav dagger`: returns the report (JSON text, what `--json` prints), the behaviour-cloning
/// model (round 0) and the final model.
#[pyfunction]
pub fn dagger_native(py: Python<'_>, kwargs_json: &str) -> PyResult<(String, NativeModel, NativeModel)> {
    let p: DaggerProtocol = read_config("dagger", kwargs_of("dagger", kwargs_json)?)?;
    let p = p.check().map_err(lib_err)?;
    let (report, trained) = run_interruptible(py, move || {
        dagger(&p, &NoProgress).map(|t| {
            let report = t.report(&p);
            (report, t)
        })
    })?
    .map_err(lib_err)?;
    let json = serde_json::to_string(&report).map_err(json_err)?;
    let (bc_needs, needs) = (trained.behaviour_cloning_needs(), trained.needs());
    Ok((json, native(trained.run.behaviour_cloning, bc_needs), native(trained.run.model, needs)))
}

/// `lfdnav robustness`: returns the report (JSON text): `seed`, `sonar_range`, `routes` and the
/// grid `points`.
#[pyfunction]
pub fn robustness_native(py: Python<'_>, kwargs_json: &str) -> PyResult<String> {
    let p: RobustnessProtocol = read_nested("robustness", kwargs_of("robustness", kwargs_json)?)?;
    let report = run_interruptible(py, move || robustness(&p, &NoProgress))?.map_err(lib_err)?;
    serde_json::to_string(&report).map_err(json_err)
}

/// `lfdnav robustness --seeds`: the sweep once per seed of `seeds` and the summary over them
/// (JSON text: `{"summary": ..., "runs": [...]}`, `summary.json` and each seed's report).
#[pyfunction]
pub fn robustness_seeds_native(py: Python<'_>, seeds: Vec<u64>, kwargs_json: &str) -> PyResult<String> {
    let p: RobustnessProtocol = read_nested("robustness", kwargs_of("robustness", kwargs_json)?)?;
    let run = run_interruptible(py, move || robustness_seeds(&p, &seeds, &NoProgress))?.map_err(lib_err)?;
    serde_json::to_string(&run).map_err(json_err)
}

/// `lfdnav unseen`: returns the report (JSON text): `seed`, `sonar_range`, `families` and the
/// per-family `rows` and per-map `maps`.
#[pyfunction]
pub fn unseen_native(py: Python<'_>, kwargs_json: &str) -> PyResult<String> {
    let p: UnseenProtocol = read_nested("unseen", kwargs_of("unseen", kwargs_json)?)?;
    let run = run_interruptible(py, move || unseen(&p, &NoProgress))?.map_err(lib_err)?;
    serde_json::to_string(&run.report()).map_err(json_err)
}

/// `lfdnav regimes`: the report (JSON text, what `--json` prints).
#[pyfunction]
pub fn regimes_native(py: Python<'_>, kwargs_json: &str) -> PyResult<String> {
    let p: RegimesProtocol = read_config("regimes", kwargs_of("regimes", kwargs_json)?)?;
    let report = run_interruptible(py, move || regimes(&p, &NoProgress))?.map_err(lib_err)?;
    serde_json::to_string(&report).map_err(json_err)
}

/// `lfdnav regimes --seeds`: the table once per seed of `seeds` and the summary over them (JSON
/// text: `{"summary": ..., "runs": [...]}`, `summary.json` and each seed's report).
#[pyfunction]
pub fn regimes_seeds_native(py: Python<'_>, seeds: Vec<u64>, kwargs_json: &str) -> PyResult<String> {
    let p: RegimesProtocol = read_config("regimes", kwargs_of("regimes", kwargs_json)?)?;
    let run = run_interruptible(py, move || regimes_seeds(&p, &seeds, &NoProgress))?.map_err(lib_err)?;
    serde_json::to_string(&run).map_err(json_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kwargs(text: &str) -> Map<String, Value> {
        serde_json::from_str(text).unwrap()
    }

    impl ArgError {
        fn message(&self) -> &str {
            match self {
                ArgError::Type(m) | ArgError::Value(m) => m,
            }
        }
    }

    #[test]
    fn sonar_noise_keywords_are_read_and_bad_models_name_the_argument() {
        let p: DaggerProtocol = read_config("dagger", kwargs(r#"{"sonar_noise": "indoor"}"#)).unwrap();
        assert_eq!(p.sonar_noise, lfdnav::core::SonarNoise::INDOOR);
        let p: RobustnessProtocol =
            read_nested("robustness", kwargs(r#"{"sonar_noise": ["indoor", "harsh"]}"#)).unwrap();
        assert_eq!(p.sonar_noise.len(), 2);
        for (func, text) in [
            ("dagger", r#"{"sonar_noise": "foggy"}"#),
            ("dagger", r#"{"sonar_noise": "hit_sigma=-0.1"}"#),
            ("robustness", r#"{"sonar_noise": ["max=0.7,rand=0.7"]}"#),
        ] {
            let e = match func {
                "dagger" => read_config::<DaggerProtocol>(func, kwargs(text)).map(|_| ()),
                _ => read_nested::<RobustnessProtocol>(func, kwargs(text)).map(|_| ()),
            };
            let ArgError::Value(m) = e.unwrap_err() else { panic!("{text}: not a value error") };
            assert!(m.contains("argument sonar_noise"), "{text}: {m}");
        }
    }

    #[test]
    fn flat_settings_split_into_the_protocol_and_its_training() {
        let p: RobustnessProtocol =
            read_nested("robustness", kwargs(r#"{"repeats": 2, "iterations": 1, "seed": 4}"#)).unwrap();
        assert_eq!((p.repeats, p.train.iterations, p.train.seed), (2, 1, 4));
        assert_eq!(p.sigmas, RobustnessProtocol::default().sigmas);
        let p: UnseenProtocol = read_nested("unseen", kwargs(r#"{"maps_per_family": 1}"#)).unwrap();
        assert_eq!((p.maps_per_family, p.train), (1, DaggerProtocol::default()));
        let p: ReproduceProtocol = read_config("reproduce", kwargs(r#"{"dagger_rounds": 0}"#)).unwrap();
        assert_eq!(p, ReproduceProtocol { dagger_rounds: 0, ..ReproduceProtocol::default() });
    }

    #[test]
    fn unknown_names_and_bad_values_are_errors_naming_them() {
        for (func, text, name, is_type) in [
            ("reproduce", r#"{"sed": 1}"#, "sed", true),
            ("reproduce", r#"{"seed": "a"}"#, "seed", true),
            ("reproduce", r#"{"seed": -1}"#, "seed", false),
            ("robustness", r#"{"train": {}}"#, "train", true),
            ("robustness", r#"{"iteratons": 1}"#, "iteratons", true),
            ("unseen", r#"{"maps_per_family": 1.5}"#, "maps_per_family", true),
        ] {
            let e = match func {
                "reproduce" => read_config::<ReproduceProtocol>(func, kwargs(text)).map(|_| ()),
                "robustness" => read_nested::<RobustnessProtocol>(func, kwargs(text)).map(|_| ()),
                _ => read_nested::<UnseenProtocol>(func, kwargs(text)).map(|_| ()),
            }
            .unwrap_err();
            assert!(e.message().contains(name), "{text}: {e:?}");
            assert_eq!(matches!(e, ArgError::Type(_)), is_type, "{text}: {e:?}");
        }
    }

    #[test]
    fn defaults_are_the_config_structs_flat() {
        let d: Map<String, Value> = serde_json::from_str(&defaults_json("robustness").unwrap()).unwrap();
        assert!(d.contains_key("sigmas") && d.contains_key("iterations") && !d.contains_key(TRAIN));
        assert_eq!(d["iterations"], lfdnav::core::dagger::DEFAULT_ITERATIONS as u64);
        let d: Map<String, Value> = serde_json::from_str(&defaults_json("reproduce").unwrap()).unwrap();
        assert_eq!((d["dagger_rounds"].as_u64(), d["seed"].as_u64()), (Some(2), Some(0)));
    }

    #[test]
    fn typed_settings_are_read_from_their_text_and_refused_naming_the_argument() {
        let p: DaggerProtocol =
            read_config("dagger", kwargs(r#"{"beta_schedule": "exp:0.5", "robot_radius": 0}"#)).unwrap();
        assert_eq!(p.beta_schedule, lfdnav::core::dagger::BetaSchedule::Exponential(0.5));
        let e =
            read_config::<DaggerProtocol>("dagger", kwargs(r#"{"beta_schedule": "sigmoid"}"#)).unwrap_err();
        assert!(e.message().starts_with("dagger(): argument beta_schedule: "), "{e:?}");
        let e = read_config::<ReproduceProtocol>("reproduce", kwargs(r#"{"class_weight": 3}"#)).unwrap_err();
        assert!(matches!(e, ArgError::Type(_)), "{e:?}");
    }
}
