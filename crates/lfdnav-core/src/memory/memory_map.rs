//! [`MemoryMap`]: the map of the readings that the `r1..r8` and `u1..u8` columns are read from —
//! the three-state [`SensedMap`] of exact sonars, or the log-odds [`BeliefMap`] of sonars that err.
//!
//! With clean sonars the two agree cell for cell along any history (`baseline::belief`'s tests),
//! so a tracker of clean readings keeps the cheaper sensed map. Under noise the sensed map
//! believes every echo — a wall one long stray reading crossed reads free for good — so a tracker
//! of noisy readings keeps the belief map, with the parameters [`BeliefParams::tuned`] for its
//! noise model: the memory columns then doubt the echoes as the belief replanner does.

use crate::baseline::{BeliefMap, BeliefParams, Sensed, SensedMap};
use crate::grid::Cell;
use crate::robot::{Heading, Pose};
use crate::sonar_noise::SonarNoise;

/// The map a [`MemoryTracker`](super::MemoryTracker) keeps of its readings (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum MemoryMap {
    /// Exact readings: what they have shown, each cell unknown, free or blocked.
    Sensed(SensedMap),
    /// Noisy readings: the log-odds grid of them, for sonars of this noise model.
    Belief(BeliefMap),
}

impl MemoryMap {
    /// A `width` × `height` map with nothing known for readings of `noise` (checked beforehand):
    /// a [`SensedMap`] when the noise is clean, else a [`BeliefMap`] with its tuned parameters.
    ///
    /// ```
    /// use lfdnav_core::memory::MemoryMap;
    /// use lfdnav_core::SonarNoise;
    /// assert!(matches!(MemoryMap::blank(4, 4, &SonarNoise::CLEAN), MemoryMap::Sensed(_)));
    /// assert!(matches!(MemoryMap::blank(4, 4, &SonarNoise::HARSH), MemoryMap::Belief(_)));
    /// ```
    pub fn blank(width: usize, height: usize, noise: &SonarNoise) -> Self {
        if noise.is_clean() {
            MemoryMap::Sensed(SensedMap::new(width, height))
        } else {
            MemoryMap::Belief(BeliefMap::of_checked(width, height, *noise, BeliefParams::tuned(noise)))
        }
    }

    /// Whether this map is of the size and kind [`MemoryMap::blank`]`(width, height, noise)`
    /// makes (its parameters included), so that a blank copy of it can stand for a fresh one.
    pub(crate) fn is_kind_of(&self, width: usize, height: usize, noise: &SonarNoise) -> bool {
        match self {
            MemoryMap::Sensed(m) => noise.is_clean() && (m.width(), m.height()) == (width, height),
            MemoryMap::Belief(m) => {
                !noise.is_clean()
                    && (m.width(), m.height()) == (width, height)
                    && m.noise() == noise
                    && *m.params() == BeliefParams::tuned(noise)
            }
        }
    }

    /// Adds the readings `sonars` of a robot at `pose` (sonars of range `max_range`).
    pub fn update(&mut self, pose: Pose, sonars: &[f32], max_range: f32) {
        match self {
            MemoryMap::Sensed(m) => {
                m.update(pose, sonars, max_range);
            }
            MemoryMap::Belief(m) => {
                m.update(pose, sonars, max_range);
            }
        }
    }

    /// What is known (believed) of `cell`; outside the map, [`Sensed::Blocked`].
    #[inline]
    pub fn get(&self, cell: Cell) -> Sensed {
        match self {
            MemoryMap::Sensed(m) => m.get(cell),
            MemoryMap::Belief(m) => m.get(cell),
        }
    }

    /// The unknown cells among `disc`'s row-major offsets from the cell at index `here`, counted
    /// per sector (the offsets' second member): the map's kind is matched once, not per cell.
    /// Every offset must land inside the map.
    pub(crate) fn unknown_per_sector(&self, here: usize, disc: &[(isize, u8)]) -> [u32; 8] {
        fn count(here: usize, disc: &[(isize, u8)], unknown: impl Fn(usize) -> bool) -> [u32; 8] {
            let mut per_sector = [0u32; 8];
            for &(offset, sector) in disc {
                per_sector[sector as usize] += u32::from(unknown(here.wrapping_add_signed(offset)));
            }
            per_sector
        }
        match self {
            MemoryMap::Sensed(m) => {
                let cells = m.cells();
                count(here, disc, |i| cells[i] == Sensed::Unknown)
            }
            MemoryMap::Belief(m) => count(here, disc, |i| m.is_unknown_at(i)),
        }
    }

    /// The steps from `from` along `direction` known (believed) legal one after the other, at
    /// most `cap`.
    #[inline]
    pub fn known_free_run(&self, from: Cell, direction: Heading, cap: u32) -> u32 {
        match self {
            MemoryMap::Sensed(m) => m.known_free_run(from, direction, cap),
            MemoryMap::Belief(m) => m.known_free_run(from, direction, cap),
        }
    }
}
