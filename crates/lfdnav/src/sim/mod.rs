//! Episodes driven from outside, many at once: what the Python environments and batch
//! evaluations run on.
//!
//! * [`SharedWorld`]: one world of a loaded map set held by an owning episode.
//! * [`reward`]: the reward of a step (goal, collision, progress along the expert's cost-to-go).
//! * [`RouteStream`]: the seeded sequence of (route, episode seed) of one environment.
//! * [`VecEpisodes`]: `N` environments stepped together, with Gymnasium's autoreset modes.
//! * [`lockstep`]: every route of a set driven together by a batch policy (one call per step on
//!   the still-running episodes), with the results of one-at-a-time runs, and rollouts recorded
//!   step by step.
//!
//! Every step is the core crate's own [`lfdnav_core::episode::Episode::step`]: these modules
//! only decide which episodes run, which action each takes and what is written out.

pub mod lockstep;
pub mod reward;
mod shared;
mod stream;
mod vec_episodes;

pub use lockstep::{drive_lockstep, Batch, BatchPolicy, EachEpisode, Rollout};
pub use shared::SharedWorld;
pub use stream::RouteStream;
pub use vec_episodes::{Autoreset, EnvSlot, VecEpisodes};

#[cfg(test)]
mod tests;
