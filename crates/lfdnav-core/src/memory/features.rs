//! [`FeatureSet`]: the catalogue of feature sets — the paper's 11, then one run of memory columns
//! each — with their names, bounds and rows.

use std::ops::Range;

use super::columns::{frontier_disc, FREE_RUN_CAP, MEMORY_COLUMNS, NO_PREVIOUS_ACTION, RECALL_START};
use super::state::MemoryState;
use crate::error::{Error, Result};
use crate::observe::{Observation, FEATURE_NAMES};

/// `a` followed by `b[start..end]`, as an array of `N` names (checked at compile time).
const fn concat<const N: usize>(
    a: &[&'static str],
    b: &[&'static str],
    start: usize,
    end: usize,
) -> [&'static str; N] {
    assert!(N == a.len() + end - start, "wrong length");
    let mut out = [""; N];
    let mut i = 0;
    while i < a.len() {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[start + i - a.len()];
        i += 1;
    }
    out
}

/// Names of the memory set's 13 features, in row order (also the CSV column names).
pub const MEMORY_FEATURE_NAMES: [&str; 13] = concat(&FEATURE_NAMES, &MEMORY_COLUMNS, 0, 2);
const TREMAUX_NAMES: [&str; 21] = concat(&FEATURE_NAMES, &MEMORY_COLUMNS, 0, 10);
const SENSED_NAMES: [&str; 19] = concat(&FEATURE_NAMES, &MEMORY_COLUMNS, 10, 18);
const FRONTIER_NAMES: [&str; 19] = concat(&FEATURE_NAMES, &MEMORY_COLUMNS, 18, 26);
const STALL_NAMES: [&str; 12] = concat(&FEATURE_NAMES, &MEMORY_COLUMNS, 26, 27);
const FULL_NAMES: [&str; 38] = concat(&FEATURE_NAMES, &MEMORY_COLUMNS, 0, 27);

/// The most features any [`FeatureSet`] has (the paper's 11 and every memory column).
pub const MAX_FEATURES: usize = FULL_NAMES.len();

/// Which numbers a policy sees: the paper's 11, then the memory columns of
/// [`FeatureSet::memory_columns`]. Names (`Display`, `FromStr`, serde) are lowercase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureSet {
    /// The paper's 11: `d1..d8, gr, dg, dr` (the default).
    #[default]
    Paper,
    /// The paper's 11, then `prev, visits`: 13.
    Memory,
    /// The memory set, then `v1..v8` (visits of the 8 neighbouring cells): 21. The neighbours are
    /// in the robot's frame, as the sonars: a rule "avoid the neighbour visited most" then reads the
    /// same at every heading, and an action is a turn relative to the heading too.
    Tremaux,
    /// The paper's 11, then `r1..r8` (remembered free runs): 19.
    Sensed,
    /// The paper's 11, then `u1..u8` (unknown cells per sector): 19.
    Frontier,
    /// The paper's 11, then `stall` (steps since the last new minimum of `dr`): 12.
    Stall,
    /// The paper's 11, then every memory column: 38.
    Full,
}

impl FeatureSet {
    /// Every set, in declaration order (paper first).
    pub const ALL: [FeatureSet; 7] = [
        FeatureSet::Paper,
        FeatureSet::Memory,
        FeatureSet::Tremaux,
        FeatureSet::Sensed,
        FeatureSet::Frontier,
        FeatureSet::Stall,
        FeatureSet::Full,
    ];

    /// The column names, in row order.
    ///
    /// ```
    /// use lfdnav_core::memory::FeatureSet;
    /// assert_eq!(FeatureSet::Paper.names().last(), Some(&"dr"));
    /// assert_eq!(&FeatureSet::Memory.names()[11..], &["prev", "visits"]);
    /// assert_eq!(&FeatureSet::Sensed.names()[11..13], &["r1", "r2"]);
    /// assert_eq!(FeatureSet::Stall.names()[11], "stall");
    /// ```
    pub fn names(self) -> &'static [&'static str] {
        match self {
            FeatureSet::Paper => &FEATURE_NAMES,
            FeatureSet::Memory => &MEMORY_FEATURE_NAMES,
            FeatureSet::Tremaux => &TREMAUX_NAMES,
            FeatureSet::Sensed => &SENSED_NAMES,
            FeatureSet::Frontier => &FRONTIER_NAMES,
            FeatureSet::Stall => &STALL_NAMES,
            FeatureSet::Full => &FULL_NAMES,
        }
    }

    /// The run of [`MEMORY_COLUMNS`] that follows the paper's 11 in a row of this set (empty for
    /// the paper's set).
    ///
    /// ```
    /// use lfdnav_core::memory::{FeatureSet, MEMORY_COLUMNS};
    /// assert_eq!(FeatureSet::Paper.memory_columns(), 0..0);
    /// assert_eq!(&MEMORY_COLUMNS[FeatureSet::Frontier.memory_columns()][..2], &["u1", "u2"]);
    /// ```
    pub const fn memory_columns(self) -> Range<usize> {
        match self {
            FeatureSet::Paper => 0..0,
            FeatureSet::Memory => 0..2,
            FeatureSet::Tremaux => 0..10,
            FeatureSet::Sensed => 10..18,
            FeatureSet::Frontier => 18..26,
            FeatureSet::Stall => 26..27,
            FeatureSet::Full => 0..27,
        }
    }

    /// The number of features (11 for the paper's set, 38 for the full one).
    pub fn len(self) -> usize {
        self.names().len()
    }

    /// Always `false` (every set has features); for clippy's `len_without_is_empty`.
    pub fn is_empty(self) -> bool {
        false
    }

    /// The largest value each column of a row of this set can take, in row order, for sonars of
    /// range `sonar_range`, maps whose diagonal is at most `diagonal` cells and episodes of at
    /// most `max_steps` steps (every column's least value is 0): the ranges `sonar_range`, the
    /// goal's region 7 and sonar 8, the distance `diagonal`; `prev` [`NO_PREVIOUS_ACTION`]; the
    /// visit counts and `stall` `max_steps` (none exceeds the steps taken); `r1..r8`
    /// [`FREE_RUN_CAP`]; `u1..u8` the cells of one 45° sector of the [`FRONTIER_RADIUS`](super::FRONTIER_RADIUS) disc.
    /// An environment's observation space is the box from 0 to these.
    ///
    /// ```
    /// use lfdnav_core::memory::{FeatureSet, FREE_RUN_CAP};
    /// let high = FeatureSet::Full.upper_bounds(10.0, 75.0, 400);
    /// assert_eq!(high.len(), FeatureSet::Full.len());
    /// assert_eq!(&high[..11], &[10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 7.0, 8.0, 75.0]);
    /// assert_eq!(&high[11..13], &[8.0, 400.0]); // prev, visits
    /// assert_eq!(high[FeatureSet::Full.names().iter().position(|&c| c == "r1").unwrap()], FREE_RUN_CAP as f32);
    /// assert_eq!(FeatureSet::Paper.upper_bounds(10.0, 75.0, 400), high[..11]);
    /// ```
    pub fn upper_bounds(self, sonar_range: f32, diagonal: f32, max_steps: usize) -> Vec<f32> {
        let steps = max_steps as f32;
        let mut sector_cells = [0u32; 8];
        for &(_, _, sector) in frontier_disc() {
            sector_cells[sector as usize] += 1;
        }
        let per_sector = sector_cells.into_iter().max().unwrap_or(0) as f32;
        let mut high = vec![sonar_range; 8];
        high.extend([7.0, 8.0, diagonal]);
        high.extend(MEMORY_COLUMNS[self.memory_columns()].iter().map(|&c| match c {
            "prev" => NO_PREVIOUS_ACTION,
            _ if c.starts_with('r') => FREE_RUN_CAP as f32,
            _ if c.starts_with('u') => per_sector,
            _ => steps, // visits, v1..v8, stall
        }));
        high
    }

    /// Whether a row of this set is a function of the current observation alone: only the
    /// paper's set; every other set reads the episode's history.
    pub fn is_memoryless(self) -> bool {
        self == FeatureSet::Paper
    }

    /// The one set whose rows have `n` features, `None` when no set or several sets have that
    /// many (the sensed and frontier sets both have 19). How a model file without a recorded
    /// feature set is read; a recorded name always wins.
    ///
    /// ```
    /// use lfdnav_core::memory::FeatureSet;
    /// assert_eq!(FeatureSet::from_len(11), Some(FeatureSet::Paper));
    /// assert_eq!(FeatureSet::from_len(13), Some(FeatureSet::Memory));
    /// assert_eq!(FeatureSet::from_len(21), Some(FeatureSet::Tremaux));
    /// assert_eq!(FeatureSet::from_len(19), None); // sensed or frontier
    /// assert_eq!(FeatureSet::from_len(14), None);
    /// ```
    pub fn from_len(n: usize) -> Option<FeatureSet> {
        let mut sets = FeatureSet::ALL.into_iter().filter(|s| s.len() == n);
        match (sets.next(), sets.next()) {
            (Some(s), None) => Some(s),
            _ => None,
        }
    }

    /// The sets whose rows have `n` features, in [`FeatureSet::ALL`] order.
    pub fn all_of_len(n: usize) -> Vec<FeatureSet> {
        FeatureSet::ALL.into_iter().filter(|s| s.len() == n).collect()
    }

    /// The set's name: `paper`, `memory`, `tremaux`, `sensed`, `frontier`, `stall` or `full`.
    pub fn name(self) -> &'static str {
        match self {
            FeatureSet::Paper => "paper",
            FeatureSet::Memory => "memory",
            FeatureSet::Tremaux => "tremaux",
            FeatureSet::Sensed => "sensed",
            FeatureSet::Frontier => "frontier",
            FeatureSet::Stall => "stall",
            FeatureSet::Full => "full",
        }
    }

    /// The first column of this set that `memory` cannot fill, `None` when it fills them all:
    /// without memory (a row from a file with no memory columns) every set but the paper's lacks
    /// its first memory column; without a [`Recall`](super::Recall) (a file with only `prev, visits`) the sets
    /// beyond `memory` lack their first column past `visits`.
    ///
    /// ```
    /// use lfdnav_core::memory::{FeatureSet, MemoryState};
    /// let old = MemoryState { prev: None, visits: 1, recall: None };
    /// assert_eq!(FeatureSet::Memory.first_missing(Some(&old)), None);
    /// assert_eq!(FeatureSet::Tremaux.first_missing(Some(&old)), Some("v1"));
    /// assert_eq!(FeatureSet::Stall.first_missing(None), Some("stall"));
    /// assert_eq!(FeatureSet::Paper.first_missing(None), None);
    /// ```
    pub fn first_missing(self, memory: Option<&MemoryState>) -> Option<&'static str> {
        let cols = self.memory_columns();
        let from = match memory {
            None => cols.start,
            Some(m) if m.recall.is_none() => cols.start.max(RECALL_START),
            Some(_) => return None,
        };
        (from < cols.end).then(|| MEMORY_COLUMNS[from])
    }

    /// Writes the row of `observation` and `memory` into the front of `out` and returns it
    /// (`len()` numbers). A column `memory` cannot fill ([`FeatureSet::first_missing`]) is `NaN`,
    /// the missing value of a feature table.
    ///
    /// ```
    /// use lfdnav_core::memory::{FeatureSet, MemoryState, Recall, MAX_FEATURES};
    /// use lfdnav_core::{Action, Observation};
    /// let obs = Observation([1.0; 11]);
    /// let mem = MemoryState { prev: Some(Action::Left90), visits: 2, recall: None };
    /// let mut buf = [0.0; MAX_FEATURES];
    /// assert_eq!(FeatureSet::Paper.fill(&obs, mem, &mut buf), &[1.0; 11]);
    /// let row = FeatureSet::Memory.fill(&obs, mem, &mut buf);
    /// assert_eq!(&row[11..], &[3.0, 2.0]);
    /// assert!(FeatureSet::Stall.fill(&obs, mem, &mut buf)[11].is_nan());
    /// let mem = MemoryState { recall: Some(Recall { stall: 4, ..Recall::default() }), ..mem };
    /// assert_eq!(FeatureSet::Stall.fill(&obs, mem, &mut buf), &[1., 1., 1., 1., 1., 1., 1., 1., 1., 1., 1., 4.]);
    /// ```
    pub fn fill<'b>(
        self,
        observation: &Observation,
        memory: MemoryState,
        out: &'b mut [f32; MAX_FEATURES],
    ) -> &'b [f32] {
        out[..11].copy_from_slice(&observation.0);
        let cols = self.memory_columns();
        if !cols.is_empty() {
            let values = memory.values();
            out[11..11 + cols.len()].copy_from_slice(&values[cols.clone()]);
        }
        &out[..self.len()]
    }

    /// Appends the row of 11 paper features `features` and `memory` to `out` (as
    /// [`FeatureSet::fill`]).
    pub fn extend_row(self, features: &[f32; 11], memory: MemoryState, out: &mut Vec<f32>) {
        out.extend_from_slice(features);
        let cols = self.memory_columns();
        if !cols.is_empty() {
            out.extend_from_slice(&memory.values()[cols]);
        }
    }
}

impl std::fmt::Display for FeatureSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for FeatureSet {
    type Err = Error;

    /// Parses one of the names of [`FeatureSet::ALL`] (surrounding blanks ignored); the error
    /// lists them.
    ///
    /// ```
    /// use lfdnav_core::memory::FeatureSet;
    /// assert_eq!("memory".parse::<FeatureSet>().unwrap(), FeatureSet::Memory);
    /// assert_eq!(" frontier".parse::<FeatureSet>().unwrap(), FeatureSet::Frontier);
    /// let e = "both".parse::<FeatureSet>().unwrap_err().to_string();
    /// assert!(e.contains("paper, memory, tremaux, sensed, frontier, stall, full"), "{e}");
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        crate::error::by_name("feature set", s, &FeatureSet::ALL, FeatureSet::name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::memory::Recall;
    use crate::robot::Action;

    #[test]
    fn names_and_parsing() {
        for s in FeatureSet::ALL {
            assert_eq!(s.to_string().parse::<FeatureSet>().unwrap(), s);
            assert_eq!(serde_json::to_string(&s).unwrap(), format!("\"{s}\""));
            assert_eq!(&s.names()[..11], &FEATURE_NAMES);
            assert_eq!(&s.names()[11..], &MEMORY_COLUMNS[s.memory_columns()], "{s}");
            assert_eq!(s.len(), 11 + s.memory_columns().len());
            assert!(s.len() <= MAX_FEATURES);
            assert_eq!(s.is_memoryless(), s == FeatureSet::Paper);
            let same = FeatureSet::all_of_len(s.len());
            assert!(same.contains(&s));
            assert_eq!(FeatureSet::from_len(s.len()), (same.len() == 1).then_some(s));
        }
        assert_eq!(FeatureSet::all_of_len(19), [FeatureSet::Sensed, FeatureSet::Frontier]);
        assert_eq!(FeatureSet::default(), FeatureSet::Paper);
        let e = "Memory".parse::<FeatureSet>().unwrap_err().to_string();
        assert!(!e.contains("--"), "names no flag: {e}");
        let mut v = Vec::new();
        FeatureSet::Memory.extend_row(
            &[0.5; 11],
            MemoryState { prev: None, visits: 4, recall: None },
            &mut v,
        );
        FeatureSet::Paper.extend_row(&[0.5; 11], MemoryState::default(), &mut v);
        assert_eq!(v.len(), 24);
        assert_eq!(&v[11..13], &[8.0, 4.0]);
    }

    #[test]
    fn every_set_s_row_is_a_slice_of_the_full_row() {
        let recall = Recall::from_counts(std::array::from_fn(|i| 100 + i as u32));
        let m = MemoryState { prev: Some(Action::Left45), visits: 3, recall: Some(recall) };
        let obs = Observation(std::array::from_fn(|i| i as f32));
        let mut buf = [0.0; MAX_FEATURES];
        let full = FeatureSet::Full.fill(&obs, m, &mut buf).to_vec();
        assert_eq!(full[11..13], [4.0, 3.0]);
        assert_eq!(full[13], 100.0);
        assert_eq!(full[37], 124.0);
        for s in FeatureSet::ALL {
            let mut buf = [0.0; MAX_FEATURES];
            let row = s.fill(&obs, m, &mut buf).to_vec();
            let cols = s.memory_columns();
            assert_eq!(row[..11], full[..11]);
            assert_eq!(row[11..], full[11 + cols.start..11 + cols.end], "{s}");
            let mut v = Vec::new();
            s.extend_row(&obs.0, m, &mut v);
            assert_eq!(v, row, "{s}");
            assert_eq!(s.first_missing(Some(&m)), None);
        }
    }
}
