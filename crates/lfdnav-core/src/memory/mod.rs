//! Optional memory features beyond the paper's 11, computed from the episode's own history in
//! constant time per step. **Off by default**; the paper's feature set is [`FeatureSet::Paper`].
//!
//! A memoryless policy on `d1..d8, gr, dg, dr` cannot tell the first pass through a junction
//! from the fifth, so in dead ends and mazes it re-enters the same cycle. The other sets append
//! numbers that let it tell them apart ([`MEMORY_COLUMNS`], in this order; `k` = 1..8 names the
//! direction of sonar `k`, i.e. heading + (k−1)·45°, so every column is in the robot's frame, as
//! the sonars and `gr` are):
//!
//! * **`prev`**: the index 0..7 of the action the driving policy chose at the previous step
//!   (the commanded action — with actuation slip the executed one may differ, and the robot does
//!   not know that), [`NO_PREVIOUS_ACTION`] = 8 at the first step;
//! * **`visits`**: how many times the robot was in the current cell before (0 on the first
//!   visit; the start cell counts as visited once at step 0);
//! * **`v1..v8`**: how many times the robot has been in the neighbouring cell along direction `k`
//!   (0 outside the map) — the marks of a Trémaux rule ("leave by the least-used passage");
//! * **`r1..r8`**: the remembered free run along direction `k`: how many consecutive steps from
//!   the current cell the map sensed so far ([`SensedMap`], every reading of the episode, not
//!   only the current one; under sonar noise the log-odds [`BeliefMap`], [`MemoryMap`]) proves
//!   (believes) legal, capped at [`FREE_RUN_CAP`] steps (a count of steps, not a
//!   distance: a diagonal step is one);
//! * **`u1..u8`**: how many cells within [`FRONTIER_RADIUS`] of the robot (Euclidean, its own
//!   cell excluded) no reading has covered yet, per 45° sector centred on direction `k` — the pull
//!   of the frontier;
//! * **`stall`**: steps since `dr` last reached a new minimum of the episode (0 at the start and
//!   at every step that comes closer to the goal than ever before).
//!
//! The named sets ([`FeatureSet`]) are the paper's 11 followed by one contiguous run of those
//! columns ([`FeatureSet::memory_columns`]).
//!
//! Every [`crate::Episode`] (the step rule of every episode) owns one [`MemoryTracker`] and
//! hands its [`MemoryState`] to the policy in [`crate::StepContext::memory`], so every policy —
//! the expert, a learner, DAgger's learner/expert mixture — sees the same, true history of the
//! episode; the demonstrations ([`crate::DemoRow::memory`]) record all of it for every row, so
//! any feature set can be chosen at training time.
//!
//! The tracker's work per step is bounded by the sonar range, [`FREE_RUN_CAP`] and
//! [`FRONTIER_RADIUS`], never by the map's size, and plans nothing (its cost is measured in
//! `docs/experiments.md`, section 5.3, by the `memory_step` bench); only creating a tracker for a new
//! map size allocates map-sized arrays.
//!
//! A policy whose action depends on [`MemoryState`] is not a function of (cell, heading): the
//! runner's loop detection (same (cell, heading) twice ⇒ the cycle repeats forever) does not
//! apply to it, and [`crate::FeaturePolicy`] reports
//! [`crate::Policy::is_deterministic`]` == false` for every set but the paper's. A cycling memory
//! policy therefore runs until the step limit and is counted as [`crate::Outcome::StepLimit`],
//! never hidden.
//!
//! [`SensedMap`]: crate::baseline::sensed::SensedMap
//! [`BeliefMap`]: crate::baseline::BeliefMap

mod columns; // the memory columns' names and bounds, the frontier disc
mod features; // FeatureSet: the catalogue of named feature sets and their rows
mod memory_map; // MemoryMap: the sensed or belief map the columns r, u are read from
mod needs; // MemoryNeeds: which columns an episode computes
mod state; // MemoryState, Recall: the memory of an episode at one step
mod tracker; // MemoryTracker: the memory kept up to date step by step

pub use columns::{FREE_RUN_CAP, FRONTIER_RADIUS, MEMORY_COLUMNS, NO_PREVIOUS_ACTION};
pub use features::{FeatureSet, MAX_FEATURES, MEMORY_FEATURE_NAMES};
pub use memory_map::MemoryMap;
pub use needs::MemoryNeeds;
pub use state::{MemoryState, Recall};
pub use tracker::{MemoryTracker, TrackerSettings};

// The tracker over real episodes, against a brute-force replay.
#[cfg(test)]
mod tests;
