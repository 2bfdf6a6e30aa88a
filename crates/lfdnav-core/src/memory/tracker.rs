//! [`MemoryTracker`]: an episode's [`MemoryState`] kept up to date step by step, computing only
//! the columns of its [`MemoryNeeds`].

use super::columns::{frontier_disc, FREE_RUN_CAP, FRONTIER_RADIUS};
use super::memory_map::MemoryMap;
use super::needs::MemoryNeeds;
use super::state::{MemoryState, Recall};
use crate::grid::Cell;
use crate::observe::Observation;
use crate::robot::{Action, Heading, Pose};
use crate::sonar_noise::SonarNoise;

/// What a [`MemoryTracker`] computes and of what readings: the columns (`needs`), the sonars'
/// range and the noise model of their readings, which decides the map the columns `r1..r8` and
/// `u1..u8` are read from ([`MemoryMap::blank`]).
///
/// ```
/// use lfdnav_core::memory::{MemoryNeeds, TrackerSettings};
/// use lfdnav_core::SonarNoise;
/// let clean = TrackerSettings::new(MemoryNeeds::ALL, 10.0);
/// assert_eq!(clean.noise, SonarNoise::CLEAN);
/// assert_eq!(clean.under(SonarNoise::HARSH).unwrap().noise, SonarNoise::HARSH);
/// assert!(clean.under(SonarNoise { hit_sigma: -1.0, ..SonarNoise::CLEAN }).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerSettings {
    /// The columns computed (the others read 0).
    pub needs: MemoryNeeds,
    /// The sonars' maximum range, in cells.
    pub max_range: f32,
    /// The noise model of the readings (checked by [`TrackerSettings::under`]).
    pub noise: SonarNoise,
}

impl TrackerSettings {
    /// The columns of `needs` from clean readings of sonars of range `max_range`.
    pub fn new(needs: MemoryNeeds, max_range: f32) -> Self {
        TrackerSettings { needs, max_range, noise: SonarNoise::CLEAN }
    }

    /// These settings for readings of `noise`; errors when the noise model is not valid
    /// ([`SonarNoise::check`], the error names the value).
    pub fn under(self, noise: SonarNoise) -> crate::Result<Self> {
        noise.check()?;
        Ok(TrackerSettings { noise, ..self })
    }
}

/// Tracks [`MemoryState`] over one episode on a `width`×`height` map, sensed with sonars of
/// range `max_range`, computing only the columns of its [`MemoryNeeds`], with the map of its
/// readings a [`MemoryMap`] for their noise ([`TrackerSettings`]).
///
/// Created at the start pose with the first observation (the start cell then counts as visited
/// once); after each step, [`MemoryTracker::record`] the action the policy chose, the pose the
/// robot is in now and what its sensors read there. [`MemoryTracker::new`] tracks every column;
/// [`MemoryTracker::with_needs`] only some (a tracker without visit counts or sensed map holds
/// no map-sized array).
///
/// ```
/// use lfdnav_core::memory::{FeatureSet, MemoryNeeds, MemoryTracker};
/// use lfdnav_core::{Action, Cell, Heading, Observation, Pose};
/// let east = |x| Pose::new(Cell::new(x, 0), Heading::new(0).unwrap());
/// let obs = Observation([0.5; 11]);
/// let mut t = MemoryTracker::new(4, 4, east(0), &obs, 10.0);
/// assert_eq!((t.state().prev, t.state().visits), (None, 0));
/// t.record(Action::Forward, east(1), &obs);
/// t.record(Action::Back, east(0), &obs);
/// assert_eq!((t.state().prev, t.state().visits), (Some(Action::Back), 1));
/// assert_eq!(t.state().recall.unwrap().stall, 2); // dr never improved
/// // Only what the paper's features read: the previous action, nothing else.
/// let mut p = MemoryTracker::with_needs(MemoryNeeds::of(FeatureSet::Paper), 4, 4, east(0), &obs, 10.0);
/// p.record(Action::Forward, east(1), &obs);
/// p.record(Action::Back, east(0), &obs);
/// assert_eq!((p.state().prev, p.state().visits, p.state().recall), (Some(Action::Back), 0, None));
/// assert!(p.sensed().is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryTracker {
    needs: MemoryNeeds,
    width: usize,
    height: usize,
    /// Visits per cell (empty unless the needs count visits).
    counts: Vec<u32>,
    max_range: f32,
    /// The noise model of the readings.
    noise: SonarNoise,
    /// The map of the readings (`None` unless the needs sense).
    sensed: Option<MemoryMap>,
    /// An empty map of this size and kind, copied at a restart (`None` with `sensed`).
    blank: Option<MemoryMap>,
    /// The frontier disc as row-major offsets on a map `disc.0` cells wide, with their sectors.
    disc: (usize, Vec<(isize, u8)>),
    best_dr: f32,
    state: MemoryState,
}

impl MemoryTracker {
    /// A tracker of every memory column at the first step of an episode on a `width`×`height`
    /// map that starts at `start`, where the sensors (of range `max_range`) read `observation`.
    pub fn new(width: usize, height: usize, start: Pose, observation: &Observation, max_range: f32) -> Self {
        Self::with_needs(MemoryNeeds::ALL, width, height, start, observation, max_range)
    }

    /// As [`MemoryTracker::new`], computing only the columns of `needs` (the others read 0).
    pub fn with_needs(
        needs: MemoryNeeds,
        width: usize,
        height: usize,
        start: Pose,
        observation: &Observation,
        max_range: f32,
    ) -> Self {
        Self::with_settings(&TrackerSettings::new(needs, max_range), width, height, start, observation)
    }

    /// A tracker of `settings` at the first step of an episode on a `width`×`height` map that
    /// starts at `start`, where the sensors read `observation`: as [`MemoryTracker::with_needs`],
    /// with the readings' map a belief map when their noise is not clean ([`MemoryMap::blank`]).
    ///
    /// ```
    /// use lfdnav_core::memory::{MemoryMap, MemoryNeeds, MemoryTracker, TrackerSettings};
    /// use lfdnav_core::{Cell, Heading, Observation, Pose, SonarNoise};
    /// let start = Pose::new(Cell::new(1, 1), Heading::new(0).unwrap());
    /// let noisy = TrackerSettings::new(MemoryNeeds::ALL, 10.0).under(SonarNoise::INDOOR).unwrap();
    /// let t = MemoryTracker::with_settings(&noisy, 8, 8, start, &Observation([0.5; 11]));
    /// assert!(matches!(t.sensed(), Some(MemoryMap::Belief(_))));
    /// ```
    pub fn with_settings(
        settings: &TrackerSettings,
        width: usize,
        height: usize,
        start: Pose,
        observation: &Observation,
    ) -> Self {
        let mut t = MemoryTracker::empty();
        t.restart(settings, width, height, start, observation, []);
        t
    }

    /// A tracker of a 0×0 map that tracks nothing: a placeholder while an episode's tracker is
    /// handed to the next one.
    pub(crate) fn empty() -> Self {
        MemoryTracker {
            needs: MemoryNeeds::NONE,
            width: 0,
            height: 0,
            counts: Vec::new(),
            max_range: 0.0,
            noise: SonarNoise::CLEAN,
            sensed: None,
            blank: None,
            disc: (0, Vec::new()),
            best_dr: f32::INFINITY,
            state: MemoryState::default(),
        }
    }

    /// Starts over at the first step of an episode, as
    /// [`MemoryTracker::with_settings`]`(settings, width, height, start, observation)` would,
    /// reusing the allocations: `visited` must hold every cell counted since the tracker was made
    /// or last restarted (an episode's trajectory), and only those counts are cleared.
    ///
    /// ```
    /// use lfdnav_core::memory::{MemoryNeeds, MemoryTracker, TrackerSettings};
    /// use lfdnav_core::{Action, Cell, Heading, Observation, Pose};
    /// let east = |x| Pose::new(Cell::new(x, 0), Heading::new(0).unwrap());
    /// let obs = Observation([0.5; 11]);
    /// let mut t = MemoryTracker::new(4, 4, east(0), &obs, 10.0);
    /// t.record(Action::Forward, east(1), &obs);
    /// let all = TrackerSettings::new(MemoryNeeds::ALL, 10.0);
    /// t.restart(&all, 4, 4, east(1), &obs, [Cell::new(0, 0), Cell::new(1, 0)]);
    /// assert_eq!(t, MemoryTracker::new(4, 4, east(1), &obs, 10.0));
    /// ```
    pub fn restart(
        &mut self,
        settings: &TrackerSettings,
        width: usize,
        height: usize,
        start: Pose,
        observation: &Observation,
        visited: impl IntoIterator<Item = Cell>,
    ) {
        let TrackerSettings { needs, max_range, noise } = *settings;
        let same_size = (width, height) == (self.width, self.height);
        (self.width, self.height) = (width, height);
        if !needs.counts_visits() {
            self.counts = Vec::new();
        } else if same_size && self.needs.counts_visits() {
            for cell in visited {
                if let Some(i) = self.index(cell) {
                    self.counts[i] = 0;
                }
            }
        } else {
            self.counts.clear();
            self.counts.resize(width * height, 0);
        }
        if !needs.senses() {
            (self.sensed, self.blank) = (None, None);
        } else {
            match (&mut self.sensed, &self.blank) {
                (Some(map), Some(blank)) if blank.is_kind_of(width, height, &noise) => map.clone_from(blank),
                _ => {
                    let blank = MemoryMap::blank(width, height, &noise);
                    self.sensed = Some(blank.clone());
                    self.blank = Some(blank);
                }
            }
            if self.disc.0 != width || self.disc.1.is_empty() {
                let w = width as isize;
                let offsets =
                    frontier_disc().iter().map(|&(dx, dy, sector)| (dy as isize * w + dx as isize, sector));
                self.disc = (width, offsets.collect());
            }
        }
        self.needs = needs;
        self.max_range = max_range;
        self.noise = noise;
        self.best_dr = f32::INFINITY;
        self.state = MemoryState::default();
        self.begin(start, observation);
    }

    /// The columns this tracker computes.
    pub fn needs(&self) -> MemoryNeeds {
        self.needs
    }

    /// The first step's memory: the start cell entered, the first readings sensed.
    fn begin(&mut self, start: Pose, observation: &Observation) {
        self.state.visits = self.enter(start.cell);
        self.sense(start, observation);
    }

    /// The row-major index of `cell`, `None` outside the map.
    fn index(&self, cell: Cell) -> Option<usize> {
        let inside =
            cell.x >= 0 && cell.y >= 0 && (cell.x as usize) < self.width && (cell.y as usize) < self.height;
        inside.then(|| cell.y as usize * self.width + cell.x as usize)
    }

    /// Counts a visit of `cell` and returns the visits before this one (0 outside the map, and
    /// when visits are not counted).
    fn enter(&mut self, cell: Cell) -> u32 {
        if !self.needs.counts_visits() {
            return 0;
        }
        let Some(i) = self.index(cell) else { return 0 };
        let c = &mut self.counts[i];
        let before = *c;
        *c = c.saturating_add(1);
        before
    }

    /// Adds the readings at `pose` to the sensed map and recomputes the [`Recall`] (the columns
    /// of the needs only).
    fn sense(&mut self, pose: Pose, observation: &Observation) {
        let needs = self.needs;
        if !needs.recalls() {
            return;
        }
        if let Some(map) = &mut self.sensed {
            map.update(pose, observation.sonars(), self.max_range);
        }
        let mut recall = Recall::default();
        if needs.has(MemoryNeeds::STALL) {
            let dr = observation.dr();
            recall.stall = match self.state.recall {
                _ if dr < self.best_dr => 0,
                Some(r) => r.stall.saturating_add(1),
                None => 0,
            };
            self.best_dr = self.best_dr.min(dr);
        }
        let cell = pose.cell;
        for k in 0..Heading::COUNT {
            let direction = pose.heading.turned(k as i32);
            let (dx, dy) = direction.offset();
            if needs.has(MemoryNeeds::NEIGHBOURS) {
                recall.neighbour_visits[k] = self.index(cell.offset(dx, dy)).map_or(0, |i| self.counts[i]);
            }
            if let (true, Some(map)) = (needs.has(MemoryNeeds::FREE_RUN), &self.sensed) {
                recall.free_run[k] = map.known_free_run(cell, direction, FREE_RUN_CAP);
            }
        }
        if let (true, Some(map)) = (needs.has(MemoryNeeds::FRONTIER), &self.sensed) {
            let heading = pose.heading.index() as usize;
            let r = FRONTIER_RADIUS;
            let inside = cell.x >= r
                && cell.y >= r
                && ((cell.x + r) as usize) < self.width
                && ((cell.y + r) as usize) < self.height;
            let mut per_sector = [0u32; 8];
            if inside {
                // The whole disc is on the map: fixed offsets from the robot's cell, no bounds.
                let here = cell.y as usize * self.width + cell.x as usize;
                per_sector = map.unknown_per_sector(here, &self.disc.1);
            } else {
                for &(dx, dy, sector) in frontier_disc() {
                    per_sector[sector as usize] +=
                        u32::from(map.get(cell.offset(dx, dy)) == crate::baseline::Sensed::Unknown);
                }
            }
            for (sector, n) in per_sector.into_iter().enumerate() {
                recall.unknown[(sector + 8 - heading) % 8] += n;
            }
        }
        self.state.recall = Some(recall);
    }

    /// The memory at the current step.
    #[inline]
    pub fn state(&self) -> MemoryState {
        self.state
    }

    /// The map the readings of this episode have sensed so far (a belief map under noise); `None`
    /// when the needs do not sense ([`MemoryNeeds::senses`]).
    pub fn sensed(&self) -> Option<&MemoryMap> {
        self.sensed.as_ref()
    }

    /// How many times the robot has been in `cell` so far this episode (0 outside the map, and
    /// when the needs do not count visits).
    pub fn visits_of(&self, cell: Cell) -> u32 {
        self.index(cell).and_then(|i| self.counts.get(i)).copied().unwrap_or(0)
    }

    /// After a step: the policy chose `action`, the robot is now at `pose`, and its sensors read
    /// `observation` there.
    pub fn record(&mut self, action: Action, pose: Pose, observation: &Observation) {
        self.state.visits = self.enter(pose.cell);
        self.state.prev = Some(action);
        self.sense(pose, observation);
    }
}
