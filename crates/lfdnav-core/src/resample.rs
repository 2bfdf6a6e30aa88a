//! Coarsening a fine map to a robot-sized cell, conservatively, in the same map frame.
//!
//! The paper's maps have one cell per robot; a real floor plan has 0.05 m cells. To drive a
//! policy trained on the former on the latter, [`resample`] merges `k × k` fine cells into one
//! coarse cell: the coarse cell is **occupied** if any fine cell under it is occupied, else
//! **unknown** if any is unknown (so unknown blocks it unless the coarse map is read with unknown
//! cells free), else **free**. Coarse cells are aligned on the map's origin (the bottom-left
//! corner, as ROS), so the origin is kept and only the resolution changes (`× k`); fine cells a
//! partial coarse cell would cover beyond the map's top or right edge count as unknown.
//! [`coarse_cell`] maps a fine cell to the coarse cell containing it, [`fine_cell`] a coarse
//! cell to the fine cell at its centre (for drawing coarse trajectories on the fine map).

use crate::error::{Error, Result};
use crate::frame::{Length, MapFrame};
use crate::grid::{Cell, OccupancyGrid};
use std::path::{Path, PathBuf};

use crate::io::ros::{read_ros_cells, write_ros_cells, CellState, RosCells};
use crate::routes_file::{read_routes_numbered, RouteRecord};

/// The whole number of fine cells per coarse cell side for a coarse cell of `size` (cells, or
/// metres on a map with frame `frame`); errors unless it is a whole number ≥ 1.
///
/// ```
/// use lfdnav_core::{Length, MapFrame};
/// use lfdnav_core::resample::factor;
/// let f = MapFrame::new(0.05, [0.0; 3], 10, 10).unwrap();
/// assert_eq!(factor(Length::Metres(0.2), Some(&f)).unwrap(), 4);
/// assert_eq!(factor(Length::Cells(3.0), None).unwrap(), 3);
/// assert!(factor(Length::Metres(0.12), Some(&f)).is_err(), "2.4 fine cells");
/// assert!(factor(Length::Cells(0.0), None).is_err());
/// ```
pub fn factor(size: Length, frame: Option<&MapFrame>) -> Result<usize> {
    let cells = size.in_cells(frame, "cell_size")?;
    let k = cells.round();
    if !(k >= 1.0 && (cells - k).abs() <= 1e-6 * k && k <= 1e6) {
        return Err(Error::setting(
            "cell_size",
            format!("{size} is {cells} fine cells: it must be a whole number of cells, at least 1"),
        ));
    }
    Ok(k as usize)
}

/// The map `cells` coarsened by `k` (see the module docs); the YAML settings are kept but for
/// the resolution, multiplied by `k`.
///
/// ```
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::io::ros::{CellState, RosCells, RosMapInfo};
/// use lfdnav_core::resample::resample;
/// // 5 x 3 fine cells, k = 2: three coarse columns, two rows aligned on the bottom-left.
/// let occupied = OccupancyGrid::from_cells(5, 3, vec![
///     false, false, false, false, false,
///     false, false, false, false, false,
///     false, false, false, true,  false,
/// ]).unwrap();
/// let unknown = OccupancyGrid::new(5, 3);
/// let fine = RosCells { occupied, unknown, info: RosMapInfo::new("m.pgm", 0.05, [1.0, 2.0, 0.0]) };
/// let coarse = resample(&fine, 2);
/// use CellState::*;
/// // The top coarse row covers one fine row above the map's top edge: unknown. The right
/// // column covers one fine column beyond the right edge: unknown. (3, 2) occupies (1, 1).
/// assert_eq!(coarse.states().collect::<Vec<_>>(), [Unknown, Unknown, Unknown, Free, Occupied, Unknown]);
/// assert_eq!((coarse.info.resolution, coarse.info.origin), (0.1, [1.0, 2.0, 0.0]));
/// ```
pub fn resample(cells: &RosCells, k: usize) -> RosCells {
    let (w, h) = (cells.occupied.width(), cells.occupied.height());
    let k = k.max(1);
    let (cw, ch) = (w.div_ceil(k), h.div_ceil(k));
    let mut state = vec![CellState::Free; cw * ch];
    let fine: Vec<CellState> = cells.states().collect();
    // The fine rows above the map's top edge that the top coarse row covers.
    let pad = ch * k - h;
    for (i, s) in state.iter_mut().enumerate() {
        let (cx, cy) = (i % cw, i / cw);
        let mut worst = CellState::Free;
        for fy in cy * k..(cy + 1) * k {
            for fx in cx * k..(cx + 1) * k {
                let here = if fy < pad || fx >= w { CellState::Unknown } else { fine[(fy - pad) * w + fx] };
                worst = match (worst, here) {
                    (CellState::Occupied, _) | (_, CellState::Occupied) => CellState::Occupied,
                    (CellState::Unknown, _) | (_, CellState::Unknown) => CellState::Unknown,
                    _ => CellState::Free,
                };
            }
        }
        *s = worst;
    }
    let layer = |want: CellState| {
        OccupancyGrid::from_cells(cw, ch, state.iter().map(|&s| s == want).collect()).expect("sized")
    };
    let mut info = cells.info.clone();
    info.resolution *= k as f64;
    RosCells { occupied: layer(CellState::Occupied), unknown: layer(CellState::Unknown), info }
}

/// The coarse cell containing fine cell `fine` of a map `fine_height` rows tall coarsened by `k`.
///
/// ```
/// use lfdnav_core::Cell;
/// use lfdnav_core::resample::{coarse_cell, fine_cell};
/// // 3 fine rows, k = 2: fine row 2 (bottom) is coarse row 1, fine rows 0-1 straddle the edge.
/// assert_eq!(coarse_cell(Cell::new(3, 2), 3, 2), Cell::new(1, 1));
/// assert_eq!(coarse_cell(Cell::new(0, 0), 3, 2), Cell::new(0, 0));
/// assert_eq!(coarse_cell(Cell::new(0, 1), 3, 2), Cell::new(0, 1));
/// assert_eq!(fine_cell(Cell::new(1, 1), 3, 2), Cell::new(3, 2));
/// ```
pub fn coarse_cell(fine: Cell, fine_height: usize, k: usize) -> Cell {
    let k = k.max(1) as i32;
    let pad = (fine_height.div_ceil(k as usize) * k as usize - fine_height) as i32;
    Cell::new(fine.x.div_euclid(k), (fine.y + pad).div_euclid(k))
}

/// The fine cell at the centre of coarse cell `coarse` (the lower-right of the middle four for
/// an even `k`), for a fine map `fine_height` rows tall coarsened by `k`.
pub fn fine_cell(coarse: Cell, fine_height: usize, k: usize) -> Cell {
    let k = k.max(1) as i32;
    let pad = (fine_height.div_ceil(k as usize) * k as usize - fine_height) as i32;
    Cell::new(coarse.x * k + k / 2, coarse.y * k + k / 2 - pad)
}

/// What [`resample_map_file`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Resampled {
    /// Fine cells per coarse cell side.
    pub factor: usize,
    /// The fine map's size in cells.
    pub fine_size: (usize, usize),
    /// The coarse map as written.
    pub coarse: RosCells,
}

/// Reads the ROS map `input`, coarsens it to cells of side `size` ([`factor`]) and writes it as
/// `output` (a YAML) with its image beside it as `<stem>.pgm` (see
/// [`crate::io::ros::write_ros_cells`]). Errors name the file: not a ROS map, a size that is not
/// a whole number of cells, a rotated frame.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::Length;
/// use lfdnav_core::resample::resample_map_file;
/// std::fs::write(dir.path().join("f.pgm"), b"P2\n4 2\n255\n255 255 255 0\n255 255 255 255\n").unwrap();
/// std::fs::write(dir.path().join("f.yaml"), "image: f.pgm\nresolution: 0.05\n").unwrap();
/// let r = resample_map_file(dir.path().join("f.yaml"), Length::Metres(0.1), dir.path().join("c.yaml")).unwrap();
/// assert_eq!((r.factor, r.coarse.occupied.cells()), (2, &[false, true][..]));
/// let back = lfdnav_core::io::ros::read_ros_cells(dir.path().join("c.yaml")).unwrap();
/// assert_eq!((back.info.resolution, back.occupied), (0.1, r.coarse.occupied));
/// ```
pub fn resample_map_file(
    input: impl AsRef<Path>,
    size: Length,
    output: impl AsRef<Path>,
) -> Result<Resampled> {
    let (input, output) = (input.as_ref(), output.as_ref());
    let ext = input.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "yaml" && ext != "yml" {
        return Err(Error::Invalid(format!(
            "{}: resampling needs a ROS map (.yaml) with a resolution",
            input.display()
        )));
    }
    let fine = read_ros_cells(input)?;
    let (w, h) = (fine.occupied.width(), fine.occupied.height());
    let frame = fine.info.frame(w, h).map_err(|e| Error::Invalid(format!("{}: {e}", input.display())))?;
    let k = factor(size, Some(&frame)).map_err(|e| e.about(&input.display().to_string()))?;
    let mut coarse = resample(&fine, k);
    let stem =
        output.file_stem().ok_or_else(|| Error::Invalid(format!("{}: not a file name", output.display())))?;
    coarse.info.image = PathBuf::from(stem).with_extension("pgm");
    write_ros_cells(output, &coarse)?;
    Ok(Resampled { factor: k, fine_size: (w, h), coarse })
}

/// The routes of `routes_path` on the fine map `fine_map` (cells or metres, see
/// [`crate::routes_file`]) as routes on the coarse map named `coarse_name` (a map [`resample_map_file`]
/// wrote with factor `k`): each start and goal becomes the coarse cell containing it.
pub fn resample_routes(
    routes_path: impl AsRef<Path>,
    fine_map: &str,
    fine: Option<&MapFrame>,
    fine_height: usize,
    k: usize,
    coarse_name: &str,
) -> Result<Vec<RouteRecord>> {
    let routes_path = routes_path.as_ref();
    let mut out = Vec::new();
    let fine_file = Path::new(fine_map).file_name();
    for mut row in read_routes_numbered(routes_path)? {
        if row.record.map != fine_map && Path::new(&row.record.map).file_name() != fine_file {
            continue;
        }
        row.resolve(fine, routes_path)?;
        let mut route = row.record.route;
        route.start = coarse_cell(route.start, fine_height, k);
        route.goal = coarse_cell(route.goal, fine_height, k);
        out.push(RouteRecord::new(coarse_name, route));
    }
    Ok(out)
}

/// The factor `k` by which the map with frame `coarse` coarsens the one with frame `fine`, as
/// [`resample`] makes it: the same origin, a resolution `k` times the fine one, and
/// `⌈fine size / k⌉` cells a side. Errors say which of these fails.
///
/// ```
/// use lfdnav_core::MapFrame;
/// use lfdnav_core::resample::factor_between;
/// let fine = MapFrame::new(0.05, [1.0, 2.0, 0.0], 604, 307).unwrap();
/// let coarse = MapFrame::new(0.4, [1.0, 2.0, 0.0], 76, 39).unwrap();
/// assert_eq!(factor_between(&coarse, &fine).unwrap(), 8);
/// assert!(factor_between(&MapFrame::new(0.4, [0.0; 3], 76, 39).unwrap(), &fine).is_err());
/// ```
pub fn factor_between(coarse: &MapFrame, fine: &MapFrame) -> Result<usize> {
    let ratio = coarse.resolution() / fine.resolution();
    let k = ratio.round();
    if !(k >= 1.0 && (ratio - k).abs() <= 1e-6 * k) {
        return Err(Error::Invalid(format!(
            "a {} m map is not a whole-number coarsening of a {} m map",
            coarse.resolution(),
            fine.resolution()
        )));
    }
    let k = k as usize;
    let same_origin = coarse
        .origin()
        .iter()
        .zip(fine.origin())
        .all(|(a, b)| (a - b).abs() <= 1e-9 * fine.resolution().max(1.0));
    let same_size =
        (coarse.width(), coarse.height()) == (fine.width().div_ceil(k), fine.height().div_ceil(k));
    if !(same_origin && same_size) {
        return Err(Error::Invalid(format!(
            "the {}x{} map at {:?} is not the {}x{} map at {:?} coarsened by {k} (lfdnav maps resample makes one)",
            coarse.width(),
            coarse.height(),
            coarse.origin(),
            fine.width(),
            fine.height(),
            fine.origin()
        )));
    }
    Ok(k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::ros::RosMapInfo;

    fn cells(w: usize, h: usize, occ: &[(i32, i32)], unk: &[(i32, i32)]) -> RosCells {
        let mut occupied = OccupancyGrid::new(w, h);
        let mut unknown = OccupancyGrid::new(w, h);
        for &(x, y) in occ {
            occupied.set_blocked(Cell::new(x, y), true).unwrap();
        }
        for &(x, y) in unk {
            unknown.set_blocked(Cell::new(x, y), true).unwrap();
        }
        RosCells { occupied, unknown, info: RosMapInfo::new("m.pgm", 0.05, [0.0; 3]) }
    }

    #[test]
    fn occupied_beats_unknown_beats_free() {
        use CellState::*;
        // 4 x 4, k = 2: exact fit, four coarse cells.
        let fine = cells(4, 4, &[(3, 0)], &[(2, 1), (0, 3)]);
        let c = resample(&fine, 2);
        assert_eq!(c.states().collect::<Vec<_>>(), vec![Free, Occupied, Unknown, Free]);
        assert_eq!(c.occupied.width(), 2);
    }

    #[test]
    fn partial_cells_are_unknown_and_the_frame_is_kept() {
        use CellState::*;
        // 3 x 3, k = 2: the coarse grid is 2 x 2 aligned bottom-left; the top row and right
        // column are half outside the map.
        let fine = cells(3, 3, &[], &[]);
        let c = resample(&fine, 2);
        assert_eq!(c.states().collect::<Vec<_>>(), vec![Unknown, Unknown, Free, Unknown]);
        let fine_frame = fine.info.frame(3, 3).unwrap();
        let coarse_frame = c.info.frame(2, 2).unwrap();
        assert_eq!(coarse_frame.origin(), fine_frame.origin());
        // A fine cell's centre lies in the coarse cell coarse_cell says, for every fine cell.
        for y in 0..3 {
            for x in 0..3 {
                let (mx, my) = fine_frame.to_metres(Cell::new(x, y));
                assert_eq!(coarse_frame.to_cell(mx, my), Some(coarse_cell(Cell::new(x, y), 3, 2)));
            }
        }
    }

    #[test]
    fn conservative_on_random_maps() {
        // Every free coarse cell covers only free fine cells.
        let mut s = 7u64;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            s >> 33
        };
        for _ in 0..50 {
            let (w, h, k) = (1 + next() as usize % 17, 1 + next() as usize % 17, 1 + next() as usize % 5);
            let occ: Vec<(i32, i32)> =
                (0..next() % 12).map(|_| ((next() % w as u64) as i32, (next() % h as u64) as i32)).collect();
            let fine = cells(w, h, &occ, &[]);
            let c = resample(&fine, k);
            for y in 0..h as i32 {
                for x in 0..w as i32 {
                    let cc = coarse_cell(Cell::new(x, y), h, k);
                    if fine.occupied.is_blocked(Cell::new(x, y)) {
                        assert!(c.occupied.is_blocked(cc), "{x},{y} k {k}");
                    }
                }
            }
        }
    }
}
