//! The documented limits on the counts a run is given (rounds, maps, routes, repeats), checked
//! where each enters — the protocol's `check`, hence the flag and the Python argument — before
//! anything is allocated or computed. The limits on sizes read from files live beside their
//! readers: [`MAX_MAP_CELLS`](lfdnav_core::grid::MAX_MAP_CELLS), the readers' byte bounds in
//! [`core::io`](lfdnav_core::io), [`MAX_ESTIMATORS`](lfdnav_ml::MAX_ESTIMATORS),
//! [`MAX_SEEDS`](crate::experiments::seeds::MAX_SEEDS).

use crate::error::{bad_setting, Result};

/// The most DAgger rounds a run takes (`--iterations`, `--dagger-rounds`).
pub const MAX_ROUNDS: usize = 1_000;

/// The most maps a run generates for one purpose: fresh DAgger maps per round, selection or
/// extra validation maps per tier, maps per unseen family (a generated map with its sonar table
/// and fields costs about 100 kB).
pub const MAX_GENERATED_MAPS: usize = 10_000;

/// The most routes or queries a run draws on one map (the expert's restarts per route are
/// bounded by [`MAX_RESTARTS`](lfdnav_core::demos::MAX_RESTARTS)).
pub const MAX_PER_MAP: usize = 10_000;

/// The most repeats of one noise setting (`robustness --repeats`).
pub const MAX_REPEATS: usize = 10_000;

/// Fails naming the setting `setting` (its neutral name) when `value` exceeds `max`.
///
/// ```
/// use lfdnav::run::limits::{check_count, MAX_ROUNDS};
/// assert!(check_count("iterations", 5, MAX_ROUNDS).is_ok());
/// let e = check_count("iterations", 1_000_000_000, MAX_ROUNDS).unwrap_err().to_string();
/// assert_eq!(e, "iterations 1000000000 is too many: at most 1000");
/// ```
pub fn check_count(setting: &'static str, value: usize, max: usize) -> Result<()> {
    if value > max {
        bad_setting!(setting, "{value} is too many: at most {max}");
    }
    Ok(())
}
