//! Pictures of maps with trajectories: the grid scaled up (default 8 px per cell), each
//! trajectory drawn as a polyline through its cell centres in its own colour (solid ones first,
//! then dashed ones on top, so that where two paths coincide both show), the start marked by a
//! green square, the goal by a red one, and a legend strip under the map: the map's name
//! ([`RenderOptions::title`]), then a swatch in each trajectory's colour and style with its label.
//!
//! [`render_rgb`] returns the picture in memory (row-major RGB bytes, e.g. for a Python
//! `render_mode="rgb_array"`); [`write_render_png`] writes it as a PNG (temporary file + rename).

use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::{Cell, OccupancyGrid};
use crate::io::png;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// One path to draw: its cells in order, a colour and a label for the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The cells visited, in order.
    pub cells: Vec<Cell>,
    /// Line colour.
    pub colour: Rgb,
    /// Legend text (letters, digits and `-_.:/()*+%,` are drawn; others become a blank).
    pub label: String,
    /// Drawn dashed, after (on top of) every solid trajectory: the gaps of the dashes show the
    /// path beneath where the two coincide.
    pub dashed: bool,
}

impl Trajectory {
    /// A solid trajectory with a colour and a label.
    pub fn new(cells: Vec<Cell>, colour: Rgb, label: impl Into<String>) -> Self {
        Trajectory { cells, colour, label: label.into(), dashed: false }
    }

    /// The same trajectory, dashed and drawn on top of the solid ones (the expert's reference
    /// path over a policy's, say).
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// Drawing options; see [`RenderOptions::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Pixels per cell side (default 8, at least 1).
    pub scale: usize,
    /// Colour of obstacles (default dark grey).
    pub obstacle: Rgb,
    /// Colour of free cells (default white).
    pub free: Rgb,
    /// Start marker colour (default green).
    pub start_colour: Rgb,
    /// Goal marker colour (default red).
    pub goal_colour: Rgb,
    /// Whether to add a legend strip below the map when some trajectory has a label or there is a
    /// title (default on).
    pub legend: bool,
    /// The first line of the legend, e.g. the map's name (default none).
    pub title: Option<String>,
    /// A robot's configuration space (see [`crate::clearance`]): cells free on the map but
    /// blocked here (the band the robot's centre keeps off) are painted `inflated_colour`.
    pub inflated: Option<OccupancyGrid>,
    /// Colour of that band (default light blue-grey).
    pub inflated_colour: Rgb,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            scale: 8,
            obstacle: [40, 40, 40],
            free: [255, 255, 255],
            start_colour: [0, 170, 0],
            goal_colour: [220, 0, 0],
            legend: true,
            title: None,
            inflated: None,
            inflated_colour: [200, 210, 225],
        }
    }
}

/// Colours for the usual pair: the learned policy (blue) and the expert (orange).
pub const POLICY_COLOUR: Rgb = [30, 90, 230];
/// See [`POLICY_COLOUR`].
pub const EXPERT_COLOUR: Rgb = [250, 140, 0];

/// A rendered picture: `width × height` pixels, row-major RGB bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height * 3` bytes, row-major, R G B.
    pub pixels: Vec<u8>,
}

impl RgbImage {
    fn new(width: usize, height: usize, fill: Rgb) -> Self {
        RgbImage { width, height, pixels: fill.repeat(width * height) }
    }

    /// The colour at pixel `(x, y)`, `None` outside.
    pub fn get(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| {
            let i = (y * self.width + x) * 3;
            [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
        })
    }

    fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = (y as usize * self.width + x as usize) * 3;
            self.pixels[i..i + 3].copy_from_slice(&c);
        }
    }

    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.put(x, y, c);
            }
        }
    }

    /// A line of the given thickness (a square brush), Bresenham. With `dash`, the brush is put
    /// only on the first [`DASH_ON`] of every [`DASH_PERIOD`] pixels, counted by `dash` across
    /// calls so that a polyline's pattern runs on through its corners.
    fn line(
        &mut self,
        (mut x0, mut y0): (i64, i64),
        (x1, y1): (i64, i64),
        half: i64,
        c: Rgb,
        mut dash: Option<&mut usize>,
    ) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let mut err = dx + dy;
        loop {
            let on = match dash.as_deref_mut() {
                Some(n) => {
                    *n += 1;
                    (*n - 1) % DASH_PERIOD < DASH_ON
                }
                None => true,
            };
            if on {
                self.rect(x0 - half, y0 - half, x0 + half, y0 + half, c);
            }
            if x0 == x1 && y0 == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x0 += sx;
            }
            if e2 <= dx {
                err += dx;
                y0 += sy;
            }
        }
    }
}

/// Pixels of a dash's period along a dashed line, and how many of them are drawn.
const DASH_PERIOD: usize = 12;
/// See [`DASH_PERIOD`].
const DASH_ON: usize = 6;
/// Pixels per font pixel of the legend's text (its 3×5 glyphs become 6×10).
const FONT_SCALE: i64 = 2;
/// Height of one legend line, pixels.
const ROW_H: usize = 14;
/// Where a legend line's text starts, pixels from the left.
const TEXT_X: i64 = 30;

/// The width in pixels of `text` in the legend's font.
fn text_width(text: &str) -> usize {
    text.chars().count() * 4 * FONT_SCALE as usize
}

/// The picture of `grid` with `trajectories`; `start` and `goal` are marked when given.
///
/// ```
/// use lfdnav_core::{Cell, OccupancyGrid};
/// use lfdnav_core::render::{render_rgb, RenderOptions, Trajectory, POLICY_COLOUR};
/// let mut g = OccupancyGrid::new(10, 6);
/// g.set_blocked(Cell::new(9, 0), true).unwrap();
/// let path = Trajectory::new(vec![Cell::new(1, 1), Cell::new(2, 2), Cell::new(3, 2)], POLICY_COLOUR, "policy");
/// let opts = RenderOptions { legend: false, ..RenderOptions::default() };
/// let img = render_rgb(&g, &[path], Some(Cell::new(1, 1)), Some(Cell::new(3, 2)), &opts).unwrap();
/// assert_eq!((img.width, img.height), (80, 48));
/// assert_eq!(img.get(75, 3), Some(opts.obstacle));
/// assert_eq!(img.get(20, 20), Some(POLICY_COLOUR)); // the centre of cell (2, 2)
/// ```
pub fn render_rgb(
    grid: &OccupancyGrid,
    trajectories: &[Trajectory],
    start: Option<Cell>,
    goal: Option<Cell>,
    options: &RenderOptions,
) -> Result<RgbImage> {
    let s = options.scale;
    if s == 0 {
        return Err(Error::Invalid("render scale must be at least 1 pixel per cell".into()));
    }
    let labelled: Vec<&Trajectory> = trajectories.iter().filter(|t| !t.label.is_empty()).collect();
    let title = options.title.as_deref().filter(|t| options.legend && !t.is_empty());
    let title_rows = usize::from(title.is_some());
    let legend_rows = if options.legend { labelled.len() } else { 0 };
    let rows = title_rows + legend_rows;
    let map_h = grid.height() * s;
    // The legend is as wide as its longest line (the map's name at the left edge, each label
    // after its swatch), so that no text is cut.
    let text_w = title
        .map(|t| 4 + text_width(t))
        .into_iter()
        .chain(labelled.iter().take(legend_rows).map(|t| TEXT_X as usize + text_width(&t.label)))
        .max()
        .unwrap_or(0)
        + 4;
    let width = (grid.width() * s).max(if rows > 0 { text_w.max(120) } else { 0 });
    let height = map_h + if rows > 0 { rows * ROW_H + 6 } else { 0 };
    if width.checked_mul(height).and_then(|n| n.checked_mul(3)).is_none_or(|n| n > 1 << 30) {
        return Err(Error::Invalid(format!("a {width}x{height} picture is too large")));
    }
    let mut img = RgbImage::new(width, height, options.free);
    if let Some(space) = &options.inflated {
        for c in grid.iter_cells().filter(|&c| grid.is_free(c) && space.is_blocked(c)) {
            let (x, y) = (c.x as i64 * s as i64, c.y as i64 * s as i64);
            img.rect(x, y, x + s as i64 - 1, y + s as i64 - 1, options.inflated_colour);
        }
    }
    for c in grid.iter_cells().filter(|&c| grid.is_blocked(c)) {
        let (x, y) = (c.x as i64 * s as i64, c.y as i64 * s as i64);
        img.rect(x, y, x + s as i64 - 1, y + s as i64 - 1, options.obstacle);
    }
    let centre = |c: Cell| (c.x as i64 * s as i64 + s as i64 / 2, c.y as i64 * s as i64 + s as i64 / 2);
    let half = (s as i64 / 8).max(0);
    // Markers go on top of the lines: the cell and a 1 px rim around it.
    let marker = |img: &mut RgbImage, c: Cell, colour: Rgb| {
        let (x, y) = (c.x as i64 * s as i64, c.y as i64 * s as i64);
        img.rect(x - 1, y - 1, x + s as i64, y + s as i64, colour);
    };
    // Solid lines first, dashed ones on top of them.
    for t in trajectories.iter().filter(|t| !t.dashed).chain(trajectories.iter().filter(|t| t.dashed)) {
        let mut dash = 0;
        match t.cells.as_slice() {
            [] => {}
            [only] => img.line(centre(*only), centre(*only), half.max(1), t.colour, None),
            cells => {
                for w in cells.windows(2) {
                    img.line(centre(w[0]), centre(w[1]), half, t.colour, t.dashed.then_some(&mut dash));
                }
            }
        }
    }
    if let Some(c) = start {
        marker(&mut img, c, options.start_colour);
    }
    if let Some(c) = goal {
        marker(&mut img, c, options.goal_colour);
    }
    let row_y = |row: usize| (map_h + 4 + row * ROW_H) as i64;
    if let Some(t) = title {
        draw_text(&mut img, 4, row_y(0), t, [0, 0, 0]);
    }
    for (row, t) in labelled.iter().take(legend_rows).enumerate() {
        let y0 = row_y(title_rows + row);
        // The swatch is a short stretch of the trajectory's line, dashed if it is.
        let mut dash = 0;
        img.line((3, y0 + 5), (24, y0 + 5), 2, t.colour, t.dashed.then_some(&mut dash));
        draw_text(&mut img, TEXT_X, y0, &t.label, [0, 0, 0]);
    }
    Ok(img)
}

/// Renders like [`render_rgb`] and writes an RGB PNG to `path` (temporary file + rename).
pub fn write_render_png(
    path: impl AsRef<Path>,
    grid: &OccupancyGrid,
    trajectories: &[Trajectory],
    start: Option<Cell>,
    goal: Option<Cell>,
    options: &RenderOptions,
) -> Result<RgbImage> {
    let img = render_rgb(grid, trajectories, start, goal, options)?;
    png::write_rgb(path.as_ref(), &img.pixels, img.width, img.height)?;
    Ok(img)
}

/// Draws `text` in a 3×5 pixel font scaled by [`FONT_SCALE`], top-left at `(x, y)`, `4 ·
/// FONT_SCALE` px per character.
fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, colour: Rgb) {
    let k = FONT_SCALE;
    for (i, ch) in text.chars().enumerate() {
        let rows = glyph(ch);
        for (dy, bits) in rows.iter().enumerate() {
            for dx in 0..3 {
                if bits & (0b100 >> dx) != 0 {
                    let (px, py) = (x + k * (4 * i as i64 + dx), y + k * dy as i64 + 1);
                    img.rect(px, py, px + k - 1, py + k - 1, colour);
                }
            }
        }
    }
}

/// A 3×5 glyph, one 3-bit row per entry (bit 2 = left column). Case-insensitive.
fn glyph(ch: char) -> [u8; 5] {
    match ch.to_ascii_uppercase() {
        'A' => [0b010, 0b101, 0b111, 0b101, 0b101],
        'B' => [0b110, 0b101, 0b110, 0b101, 0b110],
        'C' => [0b011, 0b100, 0b100, 0b100, 0b011],
        'D' => [0b110, 0b101, 0b101, 0b101, 0b110],
        'E' => [0b111, 0b100, 0b110, 0b100, 0b111],
        'F' => [0b111, 0b100, 0b110, 0b100, 0b100],
        'G' => [0b011, 0b100, 0b101, 0b101, 0b011],
        'H' => [0b101, 0b101, 0b111, 0b101, 0b101],
        'I' => [0b111, 0b010, 0b010, 0b010, 0b111],
        'J' => [0b001, 0b001, 0b001, 0b101, 0b010],
        'K' => [0b101, 0b101, 0b110, 0b101, 0b101],
        'L' => [0b100, 0b100, 0b100, 0b100, 0b111],
        'M' => [0b101, 0b111, 0b111, 0b101, 0b101],
        'N' => [0b110, 0b101, 0b101, 0b101, 0b101],
        'O' => [0b010, 0b101, 0b101, 0b101, 0b010],
        'P' => [0b110, 0b101, 0b110, 0b100, 0b100],
        'Q' => [0b010, 0b101, 0b101, 0b110, 0b011],
        'R' => [0b110, 0b101, 0b110, 0b101, 0b101],
        'S' => [0b011, 0b100, 0b010, 0b001, 0b110],
        'T' => [0b111, 0b010, 0b010, 0b010, 0b010],
        'U' => [0b101, 0b101, 0b101, 0b101, 0b111],
        'V' => [0b101, 0b101, 0b101, 0b101, 0b010],
        'W' => [0b101, 0b101, 0b111, 0b111, 0b101],
        'X' => [0b101, 0b101, 0b010, 0b101, 0b101],
        'Y' => [0b101, 0b101, 0b010, 0b010, 0b010],
        'Z' => [0b111, 0b001, 0b010, 0b100, 0b111],
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b110, 0b001, 0b010, 0b100, 0b111],
        '3' => [0b110, 0b001, 0b010, 0b001, 0b110],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b110, 0b001, 0b110],
        '6' => [0b011, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b110],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '_' => [0b000, 0b000, 0b000, 0b000, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        ':' => [0b000, 0b010, 0b000, 0b010, 0b000],
        '/' => [0b001, 0b001, 0b010, 0b100, 0b100],
        '*' => [0b000, 0b101, 0b010, 0b101, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        '(' => [0b001, 0b010, 0b010, 0b010, 0b001],
        ')' => [0b100, 0b010, 0b010, 0b010, 0b100],
        '%' => [0b101, 0b001, 0b010, 0b100, 0b101],
        ',' => [0b000, 0b000, 0b000, 0b010, 0b100],
        _ => [0; 5],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markers_lines_and_legend() {
        let g = OccupancyGrid::new(20, 10);
        let t = vec![
            Trajectory::new((2..10).map(|x| Cell::new(x, 5)).collect(), POLICY_COLOUR, "policy"),
            Trajectory::new(vec![Cell::new(2, 5), Cell::new(2, 8)], EXPERT_COLOUR, "expert A*"),
        ];
        let o = RenderOptions::default();
        let img = render_rgb(&g, &t, Some(Cell::new(2, 5)), Some(Cell::new(9, 5)), &o).unwrap();
        assert_eq!(img.width, 160);
        assert_eq!(img.height, 80 + 2 * ROW_H + 6);
        assert_eq!(img.pixels.len(), img.width * img.height * 3);
        assert_eq!(img.get(20, 44), Some(o.start_colour), "the start marker is drawn over the line");
        assert_eq!(img.get(78, 41), Some(o.goal_colour));
        assert_eq!(img.get(44, 44), Some(POLICY_COLOUR));
        assert_eq!(img.get(20, 60), Some(EXPERT_COLOUR));
        assert_eq!(img.get(5, 89), Some(POLICY_COLOUR), "legend swatch row 1");
        assert_eq!(img.get(5, 89 + ROW_H), Some(EXPERT_COLOUR), "legend swatch row 2");
        let ink = (30..100)
            .flat_map(|x| (84..96).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get(x, y) == Some([0, 0, 0]));
        assert!(ink.count() > 40, "the label is drawn, in glyphs of 2x2 pixels");
    }

    #[test]
    fn a_dashed_path_on_top_leaves_the_one_beneath_visible_and_the_map_is_named() {
        let g = OccupancyGrid::new(20, 10);
        let row: Vec<Cell> = (2..18).map(|x| Cell::new(x, 5)).collect();
        // The expert first, as callers pass it: dashed, it is drawn after the policy anyway.
        let t = vec![
            Trajectory::new(row.clone(), EXPERT_COLOUR, "expert").dashed(),
            Trajectory::new(row, POLICY_COLOUR, "policy"),
        ];
        let o = RenderOptions { title: Some("hard_07.png".into()), ..RenderOptions::default() };
        let img = render_rgb(&g, &t, None, None, &o).unwrap();
        let along: Vec<Rgb> = (20..140).map(|x| img.get(x, 44).unwrap()).collect();
        let expert = along.iter().filter(|&&c| c == EXPERT_COLOUR).count();
        let policy = along.iter().filter(|&&c| c == POLICY_COLOUR).count();
        assert!(expert > 50 && policy > 30, "both paths show where they coincide: {expert} / {policy}");
        assert_eq!(img.height, 80 + 3 * ROW_H + 6, "a title line and two legend lines");
        let ink = |y0: usize| {
            (4..100)
                .flat_map(|x| (y0..y0 + 12).map(move |y| (x, y)))
                .filter(|&(x, y)| img.get(x, y) == Some([0; 3]))
                .count()
        };
        assert!(ink(84) > 40, "the map's name is the first line");
        // A label longer than the map is wide widens the picture instead of being cut.
        let long = vec![Trajectory::new(
            vec![Cell::new(1, 1)],
            POLICY_COLOUR,
            "a label of forty characters, or nearly",
        )];
        let img = render_rgb(&g, &long, None, None, &RenderOptions::default()).unwrap();
        assert_eq!(img.width, TEXT_X as usize + text_width("a label of forty characters, or nearly") + 4);
    }

    #[test]
    fn png_output_matches_buffer_and_zero_scale_fails() {
        let dir = tempfile::tempdir().unwrap();
        let mut g = OccupancyGrid::new(5, 5);
        g.fill_rect(0, 0, 1, 1, true);
        let o = RenderOptions { scale: 3, ..RenderOptions::default() };
        let p = dir.path().join("r.png");
        let img = write_render_png(&p, &g, &[], None, None, &o).unwrap();
        let back = image::open(&p).unwrap().to_rgb8();
        assert_eq!((back.width() as usize, back.height() as usize), (15, 15));
        assert_eq!(back.into_raw(), img.pixels);
        let zero = RenderOptions { scale: 0, ..RenderOptions::default() };
        assert!(render_rgb(&g, &[], None, None, &zero).is_err());
    }
}
