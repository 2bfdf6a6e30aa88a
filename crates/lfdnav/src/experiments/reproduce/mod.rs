//! `lfdnav reproduce`: the paper in one run — the expert's demonstrations on the training maps,
//! the 26 models (each base learner fitted once, the 22 votes composed from them), their
//! held-out metrics and fit times, the validation episodes of each — and, beyond the paper,
//! DAgger rows for each of `dagger_models` (by default XGB and the best behaviour-cloning vote).
//!
//! The protocol's settings and their check are in `settings`, the map sets of a run in `sets`,
//! the run of one seed in `run`, a model's or baseline's scores on every set in `scoring`, and
//! the DAgger rows (which models, their runs) in `dagger_rows`; everything public is re-exported
//! here.

mod dagger_rows;
mod run;
mod scoring;
mod sets;
mod settings;

pub use run::{reproduce, reproduce_on, ReproduceRun, SeedCache, Timing, OPTIMISTIC_RULE, SELECTED_RULE};
pub use sets::{ReproduceSets, FEATURES};
pub use settings::{
    check, train_fraction, CheckedReproduce, ReproduceProtocol, BEST_VOTE, DEFAULT_DAGGER_MODELS,
    DEFAULT_SELECTION_MAPS, DEFAULT_TEST_FRACTION,
};
