//! # lfdnav-py: Python bindings for lfdnav
//!
//! The native module `lfdnav._lfdnav` behind the `lfdnav` Python package: maps ([`map`]), map
//! sets with the shipped sets embedded ([`mapset`]), expert demonstrations ([`demos`]), fitted
//! models ([`model`]), the validation protocol ([`evaluate`]), the experiment protocols of the
//! command line ([`protocols`]: reproduce, DAgger, robustness, unseen maps) and a step-by-step
//! simulator for the Gymnasium environment ([`sim`]). The bindings only convert: the work is done
//! by the `lfdnav` library crate (and `lfdnav-core`, `lfdnav-ml` under it), off the interpreter
//! where it is long ([`interrupt`]); every Rust error becomes a specific Python exception
//! ([`errors`]).

use pyo3::prelude::*;

pub mod demos;
pub mod errors;
pub mod evaluate;
pub mod interrupt;
pub mod map;
pub mod mapset;
pub mod model;
pub mod navigator;
pub mod protocols;
pub mod sim;
pub mod vec_env;

/// The native module `lfdnav._lfdnav`.
#[pymodule]
fn _lfdnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FEATURE_NAMES", lfdnav::core::FEATURE_NAMES.to_vec())?;
    m.add("ACTION_NAMES", lfdnav::core::Action::NAMES.to_vec())?;
    m.add("MEMORY_FEATURE_NAMES", lfdnav::core::memory::MEMORY_FEATURE_NAMES.to_vec())?;
    m.add("OUTCOME_NAMES", lfdnav::core::Outcome::NAMES.to_vec())?;
    errors::register(m)?;
    m.add_class::<map::PyMap>()?;
    m.add_class::<mapset::PyMapSet>()?;
    m.add_class::<model::NativeModel>()?;
    m.add_class::<navigator::PyNavigator>()?;
    m.add_class::<sim::NavSim>()?;
    m.add_class::<vec_env::VecNavSim>()?;
    m.add_function(wrap_pyfunction!(map::astar, m)?)?;
    m.add_function(wrap_pyfunction!(mapset::validation_maps, m)?)?;
    m.add_function(wrap_pyfunction!(mapset::training_maps, m)?)?;
    m.add_function(wrap_pyfunction!(mapset::family_map_set, m)?)?;
    m.add_function(wrap_pyfunction!(mapset::family_catalog, m)?)?;
    m.add_function(wrap_pyfunction!(demos::demos_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(demos::demo_option_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(model::derive_seed, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate_native, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate_python, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::rollouts_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::protocol_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(sim::env_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::reproduce_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::summarize_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::reproduce_seeds_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::parse_seeds_native, m)?)?;
    m.add_function(wrap_pyfunction!(demos::feature_names, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::regimes_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::regimes_seeds_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::dagger_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::robustness_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::robustness_seeds_native, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::unseen_native, m)?)?;
    Ok(())
}
