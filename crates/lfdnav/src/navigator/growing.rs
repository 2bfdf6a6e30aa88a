//! [`GrowingMemory`]: a [`MemoryTracker`] on a window of the world that grows as the robot and
//! its sonars travel, so no map size is needed up front.
//!
//! The tracker itself needs its map's size. Every cell a step can touch or read lies within
//! [`margin`] cells (Chebyshev) of the robot: the sonar footprints and the cell past an echo
//! (`⌈R⌉ + 1`), the frontier disc ([`FRONTIER_RADIUS`]), the neighbours. So while the window holds
//! that square around every pose recorded, no cell outside it was ever touched or read, and the
//! tracker's memory is the one a tracker on an unbounded map would hold. Before a pose whose
//! square reaches past the window, the window is re-made larger (at least doubled on that side)
//! and the episode so far is replayed into it: the same records in the same order give the same
//! memory, so the result is exact, and doubling keeps the replays to a logarithmic number.
//!
//! With known bounds (a map frame) the window never reaches past them, and outside them counts
//! as blocked, exactly as the simulator's map border does.

use lfdnav_core::memory::{
    FeatureSet, MemoryNeeds, MemoryState, MemoryTracker, TrackerSettings, FRONTIER_RADIUS,
};
use lfdnav_core::SonarNoise;
use lfdnav_core::{Action, Cell, Observation, Pose};

/// How far (Chebyshev, in cells) from the robot one step of a tracker with sonars of range
/// `range` can touch or read a cell.
fn margin(range: f32) -> i32 {
    (range.ceil() as i32 + 2).max(FRONTIER_RADIUS + 1)
}

/// A rectangle of world cells: the top-left corner and the size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Window {
    x0: i32,
    y0: i32,
    width: i32,
    height: i32,
}

impl Window {
    fn contains(&self, other: &Window) -> bool {
        other.x0 >= self.x0
            && other.y0 >= self.y0
            && other.x0 + other.width <= self.x0 + self.width
            && other.y0 + other.height <= self.y0 + self.height
    }

    /// The square of half-side `m` around `cell`, clipped to `bounds`.
    fn around(cell: Cell, m: i32, bounds: Option<(usize, usize)>) -> Window {
        let w = Window { x0: cell.x - m, y0: cell.y - m, width: 2 * m + 1, height: 2 * m + 1 };
        w.clipped(bounds)
    }

    fn clipped(self, bounds: Option<(usize, usize)>) -> Window {
        let Some((bw, bh)) = bounds else { return self };
        let (x0, y0) = (self.x0.max(0), self.y0.max(0));
        let x1 = (self.x0 + self.width).min(bw as i32);
        let y1 = (self.y0 + self.height).min(bh as i32);
        Window { x0, y0, width: (x1 - x0).max(0), height: (y1 - y0).max(0) }
    }

    /// This window grown to hold `need`, at least doubled on each side it grows.
    fn grown_to(self, need: &Window, bounds: Option<(usize, usize)>) -> Window {
        let (mut x0, mut y0) = (self.x0, self.y0);
        let (mut x1, mut y1) = (self.x0 + self.width, self.y0 + self.height);
        if need.x0 < x0 {
            x0 = need.x0.min(x0 - self.width);
        }
        if need.y0 < y0 {
            y0 = need.y0.min(y0 - self.height);
        }
        if need.x0 + need.width > x1 {
            x1 = (need.x0 + need.width).max(x1 + self.width);
        }
        if need.y0 + need.height > y1 {
            y1 = (need.y0 + need.height).max(y1 + self.height);
        }
        Window { x0, y0, width: x1 - x0, height: y1 - y0 }.clipped(bounds)
    }

    /// `pose` in window coordinates.
    fn local(&self, pose: Pose) -> Pose {
        Pose::new(pose.cell.offset(-self.x0, -self.y0), pose.heading)
    }
}

/// One record of the episode: the action chosen before it (`None` at the start), the pose and
/// the observation there.
type Record = (Option<Action>, Pose, Observation);

/// The memory a feature set reads, on a window that grows (see the module docs).
#[derive(Debug, Clone)]
pub(super) struct GrowingMemory {
    settings: TrackerSettings,
    bounds: Option<(usize, usize)>,
    window: Window,
    tracker: MemoryTracker,
    /// The episode so far, in world cells (empty when the needs hold no map: nothing to replay).
    log: Vec<Record>,
    /// How many times the window was re-made since the start.
    regrowths: usize,
}

impl GrowingMemory {
    /// The memory of `set` at the first step: the robot at `start` reads `observation`, with
    /// sonars of range `range` whose readings carry `noise` (checked beforehand).
    pub(super) fn start(
        set: FeatureSet,
        (range, noise): (f32, SonarNoise),
        bounds: Option<(usize, usize)>,
        start: Pose,
        observation: &Observation,
    ) -> Self {
        let needs = MemoryNeeds::of(set);
        let settings = TrackerSettings { needs, max_range: range, noise };
        let maps = needs.counts_visits() || needs.senses();
        let window = if maps {
            Window::around(start.cell, 2 * margin(range), bounds)
        } else {
            Window { x0: start.cell.x, y0: start.cell.y, width: 1, height: 1 }
        };
        let (w, h) = (window.width as usize, window.height as usize);
        let tracker = MemoryTracker::with_settings(&settings, w, h, window.local(start), observation);
        let log = if maps { vec![(None, start, *observation)] } else { Vec::new() };
        GrowingMemory { settings, bounds, window, tracker, log, regrowths: 0 }
    }

    /// After a step: `action` was chosen, the robot is now at `pose` and reads `observation`.
    pub(super) fn record(&mut self, action: Action, pose: Pose, observation: &Observation) {
        let needs = self.settings.needs;
        if needs.counts_visits() || needs.senses() {
            let need = Window::around(pose.cell, margin(self.settings.max_range), self.bounds);
            if !self.window.contains(&need) {
                self.regrow(&need);
            }
            self.log.push((Some(action), pose, *observation));
        }
        self.tracker.record(action, self.window.local(pose), observation);
    }

    /// Re-makes the window large enough for `need` and replays the episode into it.
    fn regrow(&mut self, need: &Window) {
        self.window = self.window.grown_to(need, self.bounds);
        let (w, h) = (self.window.width as usize, self.window.height as usize);
        let (_, start, first) = self.log[0];
        let mut tracker =
            MemoryTracker::with_settings(&self.settings, w, h, self.window.local(start), &first);
        for &(action, pose, observation) in &self.log[1..] {
            if let Some(a) = action {
                tracker.record(a, self.window.local(pose), &observation);
            }
        }
        self.tracker = tracker;
        self.regrowths += 1;
    }

    /// The memory at the current step.
    pub(super) fn state(&self) -> MemoryState {
        self.tracker.state()
    }

    /// The window's size in cells and how often it was re-made.
    #[cfg(test)]
    pub(super) fn extent(&self) -> ((usize, usize), usize) {
        ((self.window.width as usize, self.window.height as usize), self.regrowths)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lfdnav_core::Heading;

    #[test]
    fn the_window_grows_by_doubling_and_stays_in_bounds() {
        let w = Window { x0: 0, y0: 0, width: 10, height: 10 };
        let need = Window { x0: 8, y0: 2, width: 5, height: 5 };
        assert_eq!(w.grown_to(&need, None), Window { x0: 0, y0: 0, width: 20, height: 10 });
        assert_eq!(w.grown_to(&need, Some((15, 10))), Window { x0: 0, y0: 0, width: 15, height: 10 });
        let left = Window { x0: -3, y0: 0, width: 2, height: 2 };
        assert_eq!(w.grown_to(&left, None).x0, -10);
        assert!(w.grown_to(&left, None).contains(&left));
        assert_eq!(
            Window::around(Cell::new(1, 1), 3, Some((4, 40))),
            Window { x0: 0, y0: 0, width: 4, height: 5 }
        );
    }

    /// A long walk East from a small start window: the grown memory equals that of a tracker on
    /// a map large enough from the start, at every step, with clean readings (a sensed map) and
    /// noisy ones (a belief map).
    #[test]
    fn growing_is_exact() {
        for noise in [SonarNoise::CLEAN, SonarNoise::INDOOR] {
            growing_is_exact_under(noise);
        }
    }

    fn growing_is_exact_under(noise: SonarNoise) {
        let east = Heading::new(0).unwrap();
        let obs = |x: i32| {
            let mut o = Observation([10.0; 11]);
            o.0[1] = 1.5 + (x % 3) as f32; // a wall at varying distance to the North-East
            o.0[10] = 100.0 - x as f32;
            o
        };
        let at = |x: i32| Pose::new(Cell::new(x, 50), east);
        let mut grown = GrowingMemory::start(FeatureSet::Full, (10.0, noise), None, at(0), &obs(0));
        // The reference: the same walk shifted onto a 300 x 120 map.
        let shift = |p: Pose| Pose::new(p.cell.offset(100, 0), p.heading);
        let all = TrackerSettings::new(MemoryNeeds::ALL, 10.0).under(noise).unwrap();
        let mut reference = MemoryTracker::with_settings(&all, 300, 120, shift(at(0)), &obs(0));
        for x in 1..150 {
            let action = if x % 7 == 0 { Action::Back } else { Action::Forward };
            let x = if x % 7 == 0 { x - 2 } else { x };
            grown.record(action, at(x), &obs(x));
            reference.record(action, shift(at(x)), &obs(x));
            assert_eq!(grown.state(), reference.state(), "step to x = {x} under {noise}");
        }
        let ((w, _), regrowths) = grown.extent();
        assert!(w > 150 && (1..=4).contains(&regrowths), "{w} {regrowths}");
    }
}
