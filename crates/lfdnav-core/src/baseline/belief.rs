//! [`BeliefMap`]: a log-odds occupancy grid of what the sonars have shown (Moravec & Elfes 1985;
//! Thrun, Burgard & Fox, *Probabilistic Robotics*, ch. 9), for sonars that err.
//!
//! Each cell holds the log-odds that it is an obstacle, 0 when nothing is known; each diagonal
//! step holds the log-odds that it is illegal (a diagonal reading that ends says only that one of
//! the step's three cells is blocked, as in [`crate::baseline::SensedMap`]). A reading `r` along
//! a ray is turned into evidence by the inverse sensor model of a [`SonarNoise`] of hit σ
//! `σ(r) = hit_sigma·R + hit_sigma_per_distance·r`:
//!
//! * **free evidence** on the footprint of every step whose lattice distance lies at least
//!   [`BeliefParams::free_margin`]`·σ` before the echo — well before it, where a hit cannot have
//!   come from; a reading at the maximum range (no echo, or a missed one) gives the weaker
//!   [`BeliefParams::max_free_step`];
//! * **occupied evidence** on the steps whose lattice distance lies within
//!   [`BeliefParams::hit_width`]`·σ` of an echo below the range: the cell the step enters
//!   (straight), or the diagonal step itself;
//! * nothing beyond.
//!
//! A cell is [`Sensed::Blocked`] at log-odds [`BeliefParams::blocked_at`] or more and
//! [`Sensed::Free`] below `−`[`BeliefParams::free_at`]; a cell the robot has stood on is free for good. A diagonal step believed
//! illegal whose other two cells are believed free makes the third one blocked. With clean sonars
//! (σ 0) and [`BeliefParams::CLEAN`] every piece of evidence is decisive and the map agrees with
//! the three-state [`crate::baseline::SensedMap`] cell for cell and step for step along any
//! history (tested); with noise, later readings can clear what earlier ones blocked.
//!
//! The planner's [`StepGraph`] is kept up to date: blocks and forbidden steps are applied as they
//! arrive, and the steps around a cleared one are recomputed at the end of the update.

use crate::baseline::sensed::Sensed;
use crate::grid::{step_footprint, Cell, OccupancyGrid};
use crate::planning::StepGraph;
use crate::robot::{Heading, Pose};
use crate::sonar::{lattice_steps, ray_cells};
use crate::sonar_noise::SonarNoise;

/// The log-odds steps and thresholds of a [`BeliefMap`] (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeliefParams {
    /// Log-odds taken from a cell each time a reading below the range shows it free.
    pub free_step: f32,
    /// Log-odds taken from a cell each time a reading at the maximum range shows it free.
    pub max_free_step: f32,
    /// Log-odds added to a cell (or a diagonal step) each time an echo lands on it.
    pub occupied_step: f32,
    /// The log-odds at and above which a cell is blocked (a diagonal step illegal).
    pub blocked_at: f32,
    /// A cell is believed free below log-odds `−free_at` (0: any free evidence beyond the
    /// occupied one frees it; above 0, free evidence must outweigh the occupied by this much).
    pub free_at: f32,
    /// Log-odds are kept within `±clamp`, so that evidence can always be overturned.
    pub clamp: f32,
    /// Free evidence stops this many hit σ before the echo.
    pub free_margin: f32,
    /// Occupied evidence covers the steps within this many hit σ of the echo.
    pub hit_width: f32,
    /// A reading below this many step lengths (1 straight, √2 diagonal) makes the robot's own
    /// next step along it illegal at once, whatever was believed before (1: the reading's
    /// nearest lattice distance is that of no legal step).
    pub guard: f32,
}

impl BeliefParams {
    /// Decisive evidence: one reading decides a cell. With clean sonars the map then agrees with
    /// [`crate::baseline::SensedMap`].
    pub const CLEAN: BeliefParams = BeliefParams {
        free_step: 1.0,
        max_free_step: 1.0,
        occupied_step: 1.0,
        blocked_at: 1.0,
        free_at: 0.0,
        clamp: 1.0,
        free_margin: 0.0,
        hit_width: 0.0,
        guard: 1.0,
    };

    /// The parameters chosen on the selection maps for Gaussian hit noise alone (under `harsh`,
    /// σ 0.1 of the range; `examples/tune_belief.rs`, `docs/belief-replanner.md`): one echo
    /// within 2 σ blocks a cell, one free reading ending 1.5 σ past it clears it, and a reading
    /// under 1.5 step lengths stops the robot's next step.
    pub const GAUSSIAN: BeliefParams = BeliefParams {
        free_step: 1.6,
        max_free_step: 0.0,
        occupied_step: 0.4,
        blocked_at: 0.4,
        free_at: 0.0,
        clamp: 1.6,
        free_margin: 1.5,
        hit_width: 2.0,
        guard: 1.5,
    };

    /// The parameters chosen on the selection maps for noise with outliers (short, missed or
    /// random readings; under `indoor`): as [`BeliefParams::GAUSSIAN`], but free and occupied
    /// evidence weigh the same and up to eight echoes are remembered, so that one stray reading
    /// cannot clear a wall seen many times.
    pub const OUTLIERS: BeliefParams = BeliefParams {
        free_step: 0.4,
        max_free_step: 0.0,
        occupied_step: 0.4,
        blocked_at: 0.4,
        free_at: 0.0,
        clamp: 3.2,
        free_margin: 1.5,
        hit_width: 2.0,
        guard: 1.5,
    };

    /// The parameters chosen on the selection maps for missed echoes alone (exact hits, some
    /// readings at the full range; dropout 0.05, `max=0.05`): a reading at the full range is
    /// free evidence as strong as any other, but a cell is believed free only when free evidence
    /// outweighs the occupied by more than one reading's (`free_at`), so one missed echo cannot
    /// open a wall never seen, and the robot's next step is stopped by readings under one step.
    pub const MISSED: BeliefParams = BeliefParams {
        free_step: 0.4,
        max_free_step: 0.4,
        occupied_step: 0.4,
        blocked_at: 0.4,
        free_at: 0.6,
        clamp: 1.6,
        free_margin: 1.5,
        hit_width: 2.0,
        guard: 1.0,
    };

    /// The parameters for sonars of `noise`: [`BeliefParams::CLEAN`] when every reading is
    /// exact (the map then agrees with the sensed map), [`BeliefParams::MISSED`] when the hits
    /// are exact and the only other readings missed echoes, [`BeliefParams::OUTLIERS`] when
    /// some readings are not hits, [`BeliefParams::GAUSSIAN`] otherwise (the margins are in units
    /// of the model's hit σ, so they follow the noise).
    ///
    /// ```
    /// use lfdnav_core::baseline::BeliefParams;
    /// use lfdnav_core::SonarNoise;
    /// assert_eq!(BeliefParams::tuned(&SonarNoise::CLEAN), BeliefParams::CLEAN);
    /// assert_eq!(BeliefParams::tuned(&SonarNoise::HARSH), BeliefParams::GAUSSIAN);
    /// assert_eq!(BeliefParams::tuned(&SonarNoise::INDOOR), BeliefParams::OUTLIERS);
    /// assert_eq!(BeliefParams::tuned(&SonarNoise::CLEAN.with_dropout(0.1)), BeliefParams::MISSED);
    /// ```
    pub fn tuned(noise: &SonarNoise) -> BeliefParams {
        let exact_hits = noise.hit_sigma == 0.0 && noise.hit_sigma_per_distance == 0.0;
        if noise.is_clean() {
            BeliefParams::CLEAN
        } else if exact_hits && noise.short == 0.0 && noise.rand == 0.0 {
            BeliefParams::MISSED
        } else if noise.outlier_weight() > 0.0 {
            BeliefParams::OUTLIERS
        } else {
            BeliefParams::GAUSSIAN
        }
    }

    /// Checks every value is finite, the steps and `blocked_at` above 0, `clamp` at least
    /// `blocked_at`, the margins at least 0. The error names the field.
    pub fn check(&self) -> crate::Result<()> {
        let fields = [
            ("free_step", self.free_step, false),
            ("max_free_step", self.max_free_step, true),
            ("occupied_step", self.occupied_step, false),
            ("blocked_at", self.blocked_at, false),
            ("free_at", self.free_at, true),
            ("clamp", self.clamp, false),
            ("free_margin", self.free_margin, true),
            ("hit_width", self.hit_width, true),
            ("guard", self.guard, true),
        ];
        for (name, v, zero_ok) in fields {
            if !v.is_finite() || v < 0.0 || (!zero_ok && v == 0.0) {
                let bound = if zero_ok { ">= 0" } else { "> 0" };
                return Err(crate::Error::Invalid(format!(
                    "belief {name} must be finite and {bound}, got {v}"
                )));
            }
        }
        if self.clamp <= self.free_at {
            return Err(crate::Error::Invalid(format!(
                "belief clamp ({}) must be above free_at ({})",
                self.clamp, self.free_at
            )));
        }
        if self.clamp < self.blocked_at {
            return Err(crate::Error::Invalid(format!(
                "belief clamp ({}) must be at least blocked_at ({})",
                self.clamp, self.blocked_at
            )));
        }
        Ok(())
    }
}

impl Default for BeliefParams {
    fn default() -> Self {
        BeliefParams::CLEAN
    }
}

/// A log-odds occupancy grid of what the sonars have shown (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefMap {
    width: usize,
    height: usize,
    noise: SonarNoise,
    params: BeliefParams,
    /// The log-odds that a cell is an obstacle.
    cells: Vec<f32>,
    /// The log-odds that the diagonal step from a cell along heading `2k + 1` is illegal, at `k`;
    /// the step back is held at its other end too.
    steps: Vec<[f32; 4]>,
    /// The cells the robot has stood on: free for certain, whatever a reading says later.
    visited: Vec<bool>,
    /// Diagonal steps believed illegal that no believed-blocked cell explains yet.
    pending: Vec<(Cell, Heading)>,
    /// How many times a cell or step became blocked / stopped being blocked.
    learned: usize,
    cleared: usize,
    /// Whether something changed since `pending` was last resolved.
    dirty: bool,
    /// Cells around which something was cleared since the graph was last brought up to date:
    /// their steps, and their neighbours', are recomputed at the end of the update.
    reopened: Vec<Cell>,
    /// The cell whose exits the graph restricts to the steps believed legal (the robot's at the
    /// last update), when that removed something.
    exits: Option<Cell>,
    graph: StepGraph,
}

impl BeliefMap {
    /// A `width` × `height` map, nothing known, for sonars of `noise` with `params`. Outside it
    /// everything counts as blocked. Both are checked first ([`SonarNoise::check`],
    /// [`BeliefParams::check`]): the error names the value.
    ///
    /// ```
    /// use lfdnav_core::baseline::{BeliefMap, BeliefParams, Sensed};
    /// use lfdnav_core::{Cell, SonarNoise};
    /// let m = BeliefMap::new(4, 3, SonarNoise::CLEAN, BeliefParams::CLEAN).unwrap();
    /// assert_eq!(m.get(Cell::new(1, 1)), Sensed::Unknown);
    /// assert_eq!(m.get(Cell::new(4, 0)), Sensed::Blocked);
    /// let e = BeliefMap::new(4, 3, SonarNoise::CLEAN, BeliefParams { free_step: -1.0, ..BeliefParams::CLEAN });
    /// assert!(e.unwrap_err().to_string().contains("belief free_step"));
    /// ```
    pub fn new(width: usize, height: usize, noise: SonarNoise, params: BeliefParams) -> crate::Result<Self> {
        noise.check()?;
        params.check()?;
        Ok(Self::of_checked(width, height, noise, params))
    }

    /// [`BeliefMap::new`] of a noise and parameters already checked.
    pub(crate) fn of_checked(width: usize, height: usize, noise: SonarNoise, params: BeliefParams) -> Self {
        BeliefMap {
            width,
            height,
            noise,
            params,
            cells: vec![0.0; width * height],
            steps: vec![[0.0; 4]; width * height],
            visited: vec![false; width * height],
            pending: Vec::new(),
            learned: 0,
            cleared: 0,
            dirty: false,
            reopened: Vec::new(),
            exits: None,
            graph: StepGraph::new(&OccupancyGrid::new(width, height)),
        }
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The parameters.
    pub fn params(&self) -> &BeliefParams {
        &self.params
    }

    /// The noise model of the readings the map is built from.
    pub fn noise(&self) -> &SonarNoise {
        &self.noise
    }

    fn index(&self, cell: Cell) -> Option<usize> {
        self.graph.index(cell)
    }

    /// The log-odds that `cell` is an obstacle (`+∞` outside the map).
    pub fn log_odds(&self, cell: Cell) -> f32 {
        self.index(cell).map_or(f32::INFINITY, |i| self.cells[i])
    }

    /// What is believed of `cell`: blocked at [`BeliefParams::blocked_at`] or more, free below
    /// `−`[`BeliefParams::free_at`], unknown otherwise; outside the map, [`Sensed::Blocked`].
    pub fn get(&self, cell: Cell) -> Sensed {
        let l = self.log_odds(cell);
        if l >= self.params.blocked_at {
            Sensed::Blocked
        } else if l < -self.params.free_at {
            Sensed::Free
        } else {
            Sensed::Unknown
        }
    }

    /// Whether the cell at row-major index `i` (inside the map) is unknown: its log-odds at
    /// least `−`[`BeliefParams::free_at`] and below [`BeliefParams::blocked_at`].
    #[inline]
    pub(crate) fn is_unknown_at(&self, i: usize) -> bool {
        (-self.params.free_at..self.params.blocked_at).contains(&self.cells[i])
    }

    /// Whether `cell` is believed blocked (outside the map counts as blocked).
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.log_odds(cell) >= self.params.blocked_at
    }

    /// How many times a cell or a step came to be believed blocked; grows exactly when
    /// [`BeliefMap::update`] returns `true`.
    pub fn learned(&self) -> usize {
        self.learned
    }

    /// How many times a cell or a step stopped being believed blocked.
    pub fn cleared(&self) -> usize {
        self.cleared
    }

    /// The slot of the diagonal step from `from` along `direction` (odd heading), and of the step
    /// back at its target.
    fn step_slots(&self, from: Cell, direction: Heading) -> Option<((usize, usize), (usize, usize))> {
        let (dx, dy) = direction.offset();
        let i = self.index(from)?;
        let j = self.index(from.offset(dx, dy))?;
        Some(((i, usize::from(direction.index() / 2)), (j, usize::from(direction.turned(4).index() / 2))))
    }

    fn step_log_odds(&self, from: Cell, direction: Heading) -> f32 {
        self.step_slots(from, direction).map_or(0.0, |((i, k), _)| self.steps[i][k])
    }

    /// Whether the step from `from` along `direction` is believed illegal: `from` or a cell of
    /// its footprint is believed blocked (outside the map counts as blocked), or the diagonal
    /// step itself is.
    pub fn is_step_forbidden(&self, from: Cell, direction: Heading) -> bool {
        let (dx, dy) = direction.offset();
        self.is_blocked(from)
            || step_footprint(from, dx, dy).any(|c| self.is_blocked(c))
            || direction.is_diagonal() && self.step_log_odds(from, direction) >= self.params.blocked_at
    }

    /// Whether the step from `from` along `direction` is believed legal: every cell of its
    /// footprint is believed free.
    pub fn is_step_known_legal(&self, from: Cell, direction: Heading) -> bool {
        let (dx, dy) = direction.offset();
        step_footprint(from, dx, dy).all(|c| self.get(c) == Sensed::Free)
    }

    /// The steps from `from` along `direction` believed legal one after the other, at most `cap`
    /// ([`BeliefMap::is_step_known_legal`] of each).
    pub fn known_free_run(&self, from: Cell, direction: Heading, cap: u32) -> u32 {
        crate::baseline::sensed::free_run(from, direction, cap, |c| self.is_step_known_legal(c, direction))
    }

    /// The legal moves of the map with every cell not believed blocked taken as free, without the
    /// steps believed illegal: the graph a planner on the belief searches.
    pub fn step_graph(&self) -> &StepGraph {
        &self.graph
    }

    /// Adds the readings `sonars` of a robot at `pose` (reading `k` looks along `heading + k·45°`)
    /// of a sensor of range `max_range`, and the robot's own cell as free. The step a reading
    /// says is illegal right next to the robot is believed illegal at once, whatever came before:
    /// a planner on this map never steps where its current readings show an obstacle. Returns
    /// whether something came to be believed blocked.
    ///
    /// ```
    /// use lfdnav_core::baseline::{BeliefMap, BeliefParams, Sensed};
    /// use lfdnav_core::{Cell, Heading, Pose, SonarNoise};
    /// let noise = SonarNoise::gaussian(0.1);
    /// let params = BeliefParams { free_step: 0.4, occupied_step: 0.9, blocked_at: 1.5, clamp: 3.0,
    ///     free_margin: 1.0, hit_width: 1.0, ..BeliefParams::CLEAN };
    /// let mut m = BeliefMap::new(12, 1, noise, params).unwrap();
    /// let pose = Pose::new(Cell::new(1, 0), Heading::new(0).unwrap());
    /// let mut d = [0.5f32 * 2f32.sqrt(); 8];
    /// d[0] = 6.5; // an echo 6 cells on, at (7, 0)
    /// (d[4], d[2], d[6]) = (1.5, 0.5, 0.5);
    /// m.update(pose, &d, 10.0);
    /// assert_eq!(m.get(Cell::new(3, 0)), Sensed::Free); // well before the echo
    /// assert_eq!(m.get(Cell::new(7, 0)), Sensed::Unknown); // one echo is not enough
    /// m.update(pose, &d, 10.0);
    /// assert_eq!(m.get(Cell::new(7, 0)), Sensed::Blocked);
    /// ```
    pub fn update(&mut self, pose: Pose, sonars: &[f32], max_range: f32) -> bool {
        let before = self.learned;
        if let Some(i) = self.index(pose.cell) {
            self.set_cell(i, -self.params.clamp);
            self.visited[i] = true;
        }
        for (k, &reading) in sonars.iter().take(Heading::COUNT).enumerate() {
            let direction = pose.heading.turned(k as i32);
            self.add_reading(pose.cell, direction, reading, max_range);
        }
        for (k, &reading) in sonars.iter().take(Heading::COUNT).enumerate() {
            // A reading that says the robot's own next step is illegal: believed at once, after
            // the other readings' evidence, so none of it can undo this one.
            let direction = pose.heading.turned(k as i32);
            let unit = if direction.is_diagonal() { std::f32::consts::SQRT_2 } else { 1.0 };
            if reading.is_finite() && reading < max_range * (1.0 - 1e-6) && reading < self.params.guard * unit
            {
                self.add_illegal(pose.cell, direction, f32::INFINITY);
            }
        }
        if self.dirty {
            self.resolve();
            self.dirty = false;
        }
        // What was cleared, and the last update's restriction of the robot's exits: those cells'
        // steps as the map has them (a cell's steps depend on the cells next to it only).
        let mut reopened = std::mem::take(&mut self.reopened);
        for c in reopened.drain(..) {
            for (dx, dy) in [(0, 0), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1)] {
                self.recompute_exits(c.offset(dx, dy));
            }
        }
        self.reopened = reopened;
        if let Some(cell) = self.exits.take() {
            self.recompute_exits(cell);
        }
        // The robot leaves its cell only by a step believed legal (with clean sonars every step
        // from it is believed legal or illegal, so this removes nothing).
        let (cell, mask) = (pose.cell, self.graph.index(pose.cell).map_or(0, |i| self.graph.mask(i)));
        let allowed = mask & self.steps_where(|m, d| m.is_step_known_legal(cell, d));
        if allowed != mask {
            self.graph.set_exits(cell, allowed);
            self.exits = Some(cell);
        }
        self.learned > before
    }

    /// Sets the graph's steps out of `cell` to those not believed illegal.
    fn recompute_exits(&mut self, cell: Cell) {
        let open = self.steps_where(|m, d| !m.is_step_forbidden(cell, d));
        self.graph.set_exits(cell, open);
    }

    /// The mask of the headings `d` out of `cell` for which `holds(self, d)`.
    fn steps_where(&self, holds: impl Fn(&Self, Heading) -> bool) -> u8 {
        Heading::ALL.iter().filter(|&&d| holds(self, d)).fold(0u8, |m, d| m | 1 << d.index())
    }

    /// The inverse sensor model of one reading (module docs). Ray cells `c_0` (the robot's),
    /// `c_1`, …: step `j + 1` goes from `c_j` to `c_{j+1}`.
    fn add_reading(&mut self, origin: Cell, direction: Heading, reading: f32, max_range: f32) {
        if !reading.is_finite() || !max_range.is_finite() {
            return;
        }
        let p = self.params;
        let sigma = self.noise.hit_sigma * max_range + self.noise.hit_sigma_per_distance * reading.max(0.0);
        let echo = reading < max_range * (1.0 - 1e-6);
        let unit = if direction.is_diagonal() { std::f32::consts::SQRT_2 } else { 1.0 };
        // Legal steps believed: those whose far end `(j + ½)·unit` (the reading a wall right
        // after them gives) lies at least `free_margin·σ` before the reading; noise-free, what
        // `sonar::ray_extent` proves.
        let reach = if echo { reading } else { max_range };
        let free_steps = match (p.free_margin == 0.0, echo) {
            (true, true) => lattice_steps(reading, direction),
            (true, false) => (max_range / unit - 0.5 - 1e-3).ceil().max(0.0) as u32,
            (false, _) => floor_steps(reach - p.free_margin * sigma, unit),
        };
        let free_step = if echo { p.free_step } else { p.max_free_step };
        // Illegal steps believed: after `j` legal ones, for `j` within `hit_width·σ` of the echo.
        let nearest = lattice_steps(reading, direction);
        let (hit_lo, hit_hi) = if !echo {
            (1, 0)
        } else if p.hit_width == 0.0 {
            (nearest, nearest)
        } else {
            let w = p.hit_width * sigma;
            (lattice_steps(reading - w, direction).max(free_steps), lattice_steps(reading + w, direction))
        };
        let last = if echo { hit_hi.max(free_steps) } else { free_steps };
        let (dx, dy) = direction.offset();
        let diagonal = direction.is_diagonal();
        let mut from = origin;
        for (j, next) in (0..=last).zip(ray_cells(origin, direction)) {
            if j < free_steps {
                self.add_free(next, free_step);
                if diagonal {
                    self.add_free(from.offset(dx, 0), free_step);
                    self.add_free(from.offset(0, dy), free_step);
                    self.add_step(from, direction, -free_step);
                }
            } else if (hit_lo..=hit_hi).contains(&j) {
                let decisive = p.hit_width == 0.0 && p.occupied_step >= p.blocked_at;
                self.add_illegal(from, direction, if decisive { f32::INFINITY } else { p.occupied_step });
            }
            from = next;
        }
    }

    fn add_free(&mut self, cell: Cell, amount: f32) {
        if let Some(i) = self.index(cell) {
            let l = self.cells[i] - amount;
            self.set_cell(i, l);
        }
    }

    /// Sets cell `i`'s log-odds (clamped), keeping the counts, the graph and the pending steps.
    fn set_cell(&mut self, i: usize, l: f32) {
        let p = self.params;
        let l = if self.visited[i] { -p.clamp } else { l.clamp(-p.clamp, p.clamp) };
        let old = self.cells[i];
        if old == l {
            return;
        }
        self.cells[i] = l;
        let cell = Cell::new((i % self.width) as i32, (i / self.width) as i32);
        let (was, is) = (old >= p.blocked_at, l >= p.blocked_at);
        if is && !was {
            self.learned += 1;
            self.graph.block(cell);
        } else if was && !is {
            self.cleared += 1;
            self.graph.mark_free(cell);
            self.reopened.push(cell);
        }
        if (old < -p.free_at) != (l < -p.free_at) || was != is {
            self.dirty = true;
        }
    }

    /// Evidence that the step from `from` along `direction` is illegal, of `amount` (`∞`: at once).
    fn add_illegal(&mut self, from: Cell, direction: Heading, amount: f32) {
        let (dx, dy) = direction.offset();
        if !direction.is_diagonal() {
            if let Some(i) = self.index(from.offset(dx, dy)) {
                let l = if amount.is_infinite() {
                    self.cells[i].max(self.params.blocked_at)
                } else {
                    self.cells[i] + amount
                };
                self.set_cell(i, l);
            }
            return;
        }
        if amount.is_infinite() && step_footprint(from, dx, dy).any(|c| self.is_blocked(c)) {
            return; // already explained by an obstacle (or the border)
        }
        if amount.is_infinite() {
            let l = self.step_log_odds(from, direction).max(self.params.blocked_at);
            let now = self.step_log_odds(from, direction);
            self.add_step(from, direction, l - now);
        } else {
            self.add_step(from, direction, amount);
        }
    }

    /// Adds `amount` to the diagonal step's log-odds (both ends), keeping the counts and graph.
    fn add_step(&mut self, from: Cell, direction: Heading, amount: f32) {
        let Some(((i, k), (j, m))) = self.step_slots(from, direction) else { return };
        let p = self.params;
        let old = self.steps[i][k];
        let l = (old + amount).clamp(-p.clamp, p.clamp);
        if l == old {
            return;
        }
        self.steps[i][k] = l;
        self.steps[j][m] = l;
        let (was, is) = (old >= p.blocked_at, l >= p.blocked_at);
        if is && !was {
            let (dx, dy) = direction.offset();
            if step_footprint(from, dx, dy).any(|c| self.is_blocked(c)) {
                return; // explained: nothing new to forbid
            }
            self.learned += 1;
            self.graph.forbid(from, direction);
            self.pending.push((from, direction));
            self.dirty = true;
        } else if was && !is {
            self.cleared += 1;
            let (dx, dy) = direction.offset();
            self.reopened.extend([from, from.offset(dx, dy)]);
        }
    }

    /// Blocks the one cell of every pending illegal diagonal step whose other two are believed
    /// free, until nothing changes; drops steps an obstacle explains or that are no longer
    /// believed illegal.
    fn resolve(&mut self) {
        loop {
            let mut changed = false;
            let mut k = 0;
            while k < self.pending.len() {
                let (from, direction) = self.pending[k];
                let (dx, dy) = direction.offset();
                let cells = [from.offset(dx, dy), from.offset(dx, 0), from.offset(0, dy)];
                if self.step_log_odds(from, direction) < self.params.blocked_at
                    || cells.iter().any(|&c| self.is_blocked(c))
                {
                    self.pending.swap_remove(k);
                    continue;
                }
                let mut unknown = cells.iter().filter(|&&c| self.get(c) != Sensed::Free);
                if let (Some(&only), None) = (unknown.next(), unknown.next()) {
                    if let Some(i) = self.index(only) {
                        let l = self.cells[i].max(self.params.blocked_at);
                        self.set_cell(i, l);
                    }
                    self.pending.swap_remove(k);
                    changed = true;
                    continue;
                }
                k += 1;
            }
            if !changed {
                return;
            }
        }
    }
}

/// The number of whole steps of `unit` whose far end `(j + ½)·unit` lies within `reach`.
fn floor_steps(reach: f32, unit: f32) -> u32 {
    let k = (reach / unit - 0.5).floor();
    if k.is_finite() && k > 0.0 {
        k as u32
    } else {
        0
    }
}
