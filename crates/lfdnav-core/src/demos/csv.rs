//! The CSV format of demonstrations ([`DEMO_HEADER`], the schema in the docs of
//! [`crate::demos`]): writing rows ([`write_demos_csv`], [`write_demos_to`]) and reading them back
//! by column name ([`read_demos_csv`], [`parse_demos_csv`]), files older than the memory columns
//! included.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::memory::{MemoryState, Recall};
use crate::robot::Action;

use super::DemoRow;

/// The CSV header of a demonstrations file: the 17 columns of the files written before the
/// recall columns existed, then [`crate::memory::MEMORY_COLUMNS`] from `v1` on.
pub const DEMO_HEADER: [&str; 42] = [
    "map", "route", "step", "d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr", "prev",
    "visits", "action", "v1", "v2", "v3", "v4", "v5", "v6", "v7", "v8", "r1", "r2", "r3", "r4", "r5", "r6",
    "r7", "r8", "u1", "u2", "u3", "u4", "u5", "u6", "u7", "u8", "stall",
];

/// The position in [`DEMO_HEADER`] of the first recall column (`v1`).
const RECALL_COLUMN: usize = 17;

/// The columns a demonstrations file must have (older files lack `prev,visits`).
const REQUIRED_COLUMNS: [&str; 15] =
    ["map", "route", "step", "d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr", "action"];

/// Writes `rows` as CSV with [`DEMO_HEADER`] to `path`, through a temporary file in the same
/// folder renamed into place. A row without memory (or without its recall) gets empty cells
/// there.
pub fn write_demos_csv(path: &Path, rows: &[DemoRow]) -> Result<()> {
    crate::io::atomic::write_atomically(path, |out| write_demos_to(out, rows, path).map(|_| ()))
}

/// Writes `rows` as CSV with [`DEMO_HEADER`] to `out` and hands `out` back (flushed by the CSV
/// writer); `path` only names the destination in errors. [`write_demos_csv`] writes a file with it.
///
/// ```
/// use std::path::Path;
/// use lfdnav_core::demos::{parse_demos_csv, write_demos_to, DemoRow};
/// use lfdnav_core::Action;
/// let row = DemoRow {
///     map: "m.png".into(), route: 0, step: 3, features: [0.5; 11], memory: None,
///     label: Action::from_index(2).unwrap(),
/// };
/// let bytes = write_demos_to(Vec::new(), &[row.clone()], Path::new("mem.csv")).unwrap();
/// assert_eq!(parse_demos_csv(&bytes[..], Path::new("mem.csv")).unwrap(), vec![row]);
/// ```
pub fn write_demos_to<W: Write>(out: W, rows: &[DemoRow], path: &Path) -> Result<W> {
    let mut w = csv::Writer::from_writer(out);
    let csv_err = |e: csv::Error| Error::Invalid(format!("{}: {e}", path.display()));
    w.write_record(DEMO_HEADER).map_err(csv_err)?;
    let mut record: Vec<String> = Vec::with_capacity(DEMO_HEADER.len());
    for r in rows {
        record.clear();
        record.push(r.map.clone());
        record.push(r.route.to_string());
        record.push(r.step.to_string());
        record.extend(r.features.iter().map(|f| f.to_string()));
        match r.memory {
            Some(m) => {
                let [prev, visits] = m.features();
                record.push(prev.to_string());
                record.push(visits.to_string());
            }
            None => record.extend([String::new(), String::new()]),
        }
        record.push(r.label.index().to_string());
        match r.memory.and_then(|m| m.recall) {
            Some(recall) => record.extend(recall.counts().iter().map(|c| c.to_string())),
            None => record.resize(DEMO_HEADER.len(), String::new()),
        }
        w.write_record(&record).map_err(csv_err)?;
    }
    w.into_inner().map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))
}

/// Reads a demonstrations CSV. Columns are found by name (others are ignored); every column of
/// [`DEMO_HEADER`] must be present except the memory columns, which older files lack: without
/// `prev,visits` the rows get [`DemoRow::memory`] `None` (as do rows whose memory cells are all
/// empty), without `v1..stall` a memory whose recall is `None` (as do rows whose recall cells are
/// all empty). A header with only some of a group's columns, or a row with only some of a
/// group's cells, is an error. A malformed row is an [`Error::Parse`] naming the file and the
/// 1-based line.
pub fn read_demos_csv(path: &Path) -> Result<Vec<DemoRow>> {
    parse_demos_csv(crate::io::open_input(path, crate::io::MAX_DEMOS_CSV_BYTES)?, path)
}

/// Parses a demonstrations CSV from `input` (bytes in memory, or a file) as [`read_demos_csv`]
/// does; `path` only names the source in errors.
///
/// ```
/// use std::path::Path;
/// use lfdnav_core::demos::parse_demos_csv;
/// let e = parse_demos_csv(&b"map,route\n"[..], Path::new("d.csv")).unwrap_err();
/// assert!(e.to_string().starts_with("d.csv:1: header"), "{e}");
/// ```
pub fn parse_demos_csv(input: impl std::io::Read, path: &Path) -> Result<Vec<DemoRow>> {
    let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(input);
    let headers = reader.headers().map_err(|e| csv_parse_error(path, e))?.clone();
    let find = |name: &str| headers.iter().position(|h| h.trim() == name);
    let missing: Vec<&str> = REQUIRED_COLUMNS.iter().copied().filter(|c| find(c).is_none()).collect();
    if !missing.is_empty() {
        return Err(Error::parse(
            path,
            1,
            format!(
                "header {:?} lacks {}; expected {}",
                headers.iter().collect::<Vec<_>>(),
                missing.join(","),
                DEMO_HEADER.join(",")
            ),
        ));
    }
    // Column of each DEMO_HEADER name (prev/visits may be absent).
    let cols: Vec<Option<usize>> = DEMO_HEADER.iter().map(|c| find(c)).collect();
    let (prev_col, visits_col) = (cols[14], cols[15]);
    if prev_col.is_some() != visits_col.is_some() {
        return Err(Error::parse(path, 1, "the header has only one of prev, visits"));
    }
    let recall_cols = &cols[RECALL_COLUMN..];
    let lacking: Vec<&str> = DEMO_HEADER[RECALL_COLUMN..]
        .iter()
        .zip(recall_cols)
        .filter(|(_, c)| c.is_none())
        .map(|(n, _)| *n)
        .collect();
    let has_recall = lacking.is_empty();
    if !has_recall && lacking.len() < recall_cols.len() {
        return Err(Error::parse(
            path,
            1,
            format!("the header has some of the recall columns but lacks {}", lacking.join(",")),
        ));
    }
    if has_recall && prev_col.is_none() {
        return Err(Error::parse(
            path,
            1,
            "the header has the recall columns v1..stall but not prev, visits",
        ));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_parse_error(path, e))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let bad = |msg: String| Error::parse(path, line, msg);
        if record.len() != headers.len() {
            return Err(bad(format!("{} fields, expected {}", record.len(), headers.len())));
        }
        let cell = |i: usize| record[cols[i].expect("required column")].trim();
        let int = |i: usize| -> Result<usize> {
            cell(i).parse().map_err(|_| bad(format!("{} = {:?} is not an integer", DEMO_HEADER[i], cell(i))))
        };
        let mut features = [0.0f32; 11];
        for (k, f) in features.iter_mut().enumerate() {
            let field = cell(3 + k);
            *f =
                field.parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                    bad(format!("{} = {field:?} is not a finite number", DEMO_HEADER[3 + k]))
                })?;
        }
        let memory = match (prev_col, visits_col) {
            (Some(p), Some(v)) if !(record[p].trim().is_empty() && record[v].trim().is_empty()) => {
                let prev = match int(14)? {
                    8 => None,
                    a => Some(Action::from_index(a).ok_or_else(|| bad(format!("prev {a} is not in 0..8")))?),
                };
                let visits = u32::try_from(int(15)?).map_err(|_| bad("visits is too large".into()))?;
                Some(MemoryState { prev, visits, recall: None })
            }
            _ => None,
        };
        let recall = if has_recall {
            let cells: Vec<&str> = recall_cols.iter().map(|c| record[c.expect("checked")].trim()).collect();
            let filled = cells.iter().filter(|c| !c.is_empty()).count();
            if filled == 0 {
                None
            } else {
                let mut counts = [0u32; 25];
                for (k, (count, field)) in counts.iter_mut().zip(&cells).enumerate() {
                    let name = DEMO_HEADER[RECALL_COLUMN + k];
                    *count = field.parse().map_err(|_| {
                        bad(format!("{name} = {field:?} is not a whole number of at most 32 bits"))
                    })?;
                }
                Some(Recall::from_counts(counts))
            }
        } else {
            None
        };
        let memory = match (memory, recall) {
            (Some(m), recall) => Some(MemoryState { recall, ..m }),
            (None, None) => None,
            (None, Some(_)) => {
                return Err(bad("the recall cells are filled but prev, visits are empty".into()))
            }
        };
        let a = int(16)?;
        let action = Action::from_index(a).ok_or_else(|| bad(format!("action {a} is not in 0..7")))?;
        rows.push(DemoRow {
            map: record[cols[0].expect("required column")].to_string(),
            route: int(1)?,
            step: int(2)?,
            features,
            memory,
            label: action,
        });
    }
    Ok(rows)
}

fn csv_parse_error(path: &Path, e: csv::Error) -> Error {
    let line = e.position().map_or(0, |p| p.line() as usize);
    Error::parse(path, line, e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demos::tests::sample;
    use crate::demos::{expert_demonstrations, DemoSource};

    #[test]
    fn csv_round_trip_and_errors() {
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m,1", world: &w, routes: &routes }]).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("demos.csv");
        write_demos_csv(&path, &rows).unwrap();
        assert_eq!(read_demos_csv(&path).unwrap(), rows);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("map,route,step,d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,prev,visits,action,v1,"));
        assert!(text.starts_with(&(DEMO_HEADER.join(",") + "\n")));
        assert!(rows.iter().all(|r| r.memory.is_some_and(|m| m.recall.is_some())));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");

        let bad = dir.path().join("bad.csv");
        let header = REQUIRED_COLUMNS.join(",");
        std::fs::write(
            &bad,
            format!("{header}\nm,0,0,1,1,1,1,1,1,1,1,0,0,3,2\nm,0,1,1,1,x,1,1,1,1,1,0,0,3,2\n"),
        )
        .unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:3") && e.contains("d3"), "{e}");
        std::fs::write(&bad, format!("{header}\nm,0,0,1,1,1,1,1,1,1,1,0,0,3,8\n")).unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("bad.csv:2"));
        std::fs::write(&bad, format!("{header}\nm,0,0,1,1\n")).unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("bad.csv:2"));
        std::fs::write(&bad, "map,route\n").unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("bad.csv:1"));
        // Memory columns: read by name, 8 = no previous action, out of range is an error.
        let v17 = DEMO_HEADER[..RECALL_COLUMN].join(",");
        std::fs::write(&bad, format!("{v17}\nm,0,0,1,1,1,1,1,1,1,1,0,0,3,9,0,2\n")).unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:2") && e.contains("prev 9"), "{e}");
        std::fs::write(&bad, format!("{header},prev\nm,0,0,1,1,1,1,1,1,1,1,0,0,3,2,8\n")).unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("only one of prev"));
        let reordered = "action,visits,prev,dr,dg,gr,d8,d7,d6,d5,d4,d3,d2,d1,step,route,map";
        std::fs::write(&bad, format!("{reordered}\n2,3,8,5,0,1,8,7,6,5,4,3,2,1,4,0,m\n")).unwrap();
        let row = &read_demos_csv(&bad).unwrap()[0];
        assert_eq!(row.features, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 1.0, 0.0, 5.0]);
        assert_eq!(row.memory, Some(MemoryState { prev: None, visits: 3, recall: None }));
        assert_eq!((row.step, row.label), (4, Action::from_index(2).unwrap()));
    }

    #[test]
    fn old_files_without_memory_columns_still_load() {
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m", world: &w, routes: &routes }]).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.csv");
        let mut text = REQUIRED_COLUMNS.join(",") + "\n";
        for r in &rows {
            let f: Vec<String> = r.features.iter().map(|v| v.to_string()).collect();
            text += &format!("{},{},{},{},{}\n", r.map, r.route, r.step, f.join(","), r.label.index());
        }
        std::fs::write(&path, text).unwrap();
        let old = read_demos_csv(&path).unwrap();
        assert_eq!(old.len(), rows.len());
        for (o, r) in old.iter().zip(&rows) {
            assert_eq!((o.memory, &o.features, o.label), (None, &r.features, r.label));
        }
        // Rows without memory are written with empty memory cells and read back as None.
        write_demos_csv(&path, &old).unwrap();
        assert_eq!(read_demos_csv(&path).unwrap(), old);
    }

    #[test]
    fn the_recall_columns_are_the_memory_columns_after_visits() {
        assert_eq!(&DEMO_HEADER[RECALL_COLUMN..], &crate::memory::MEMORY_COLUMNS[2..]);
        assert_eq!(&DEMO_HEADER[14..16], &crate::memory::MEMORY_COLUMNS[..2]);
        assert_eq!(DEMO_HEADER[16], "action");
    }

    #[test]
    fn files_without_the_recall_columns_load_for_the_sets_they_serve() {
        use crate::memory::FeatureSet;
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m", world: &w, routes: &routes }]).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v17.csv");
        // A file of the 17 columns written before the recall columns existed.
        let mut text = DEMO_HEADER[..RECALL_COLUMN].join(",") + "\n";
        for r in &rows {
            let f: Vec<String> = r.features.iter().map(|v| v.to_string()).collect();
            let [p, v] = r.memory.unwrap().features();
            text +=
                &format!("{},{},{},{},{p},{v},{}\n", r.map, r.route, r.step, f.join(","), r.label.index());
        }
        std::fs::write(&path, text).unwrap();
        let old = read_demos_csv(&path).unwrap();
        for (o, r) in old.iter().zip(&rows) {
            let m = o.memory.expect("prev, visits are there");
            assert_eq!(
                (m.prev, m.visits, m.recall),
                (r.memory.unwrap().prev, r.memory.unwrap().visits, None)
            );
            assert_eq!(FeatureSet::Memory.first_missing(o.memory.as_ref()), None);
            assert_eq!(FeatureSet::Sensed.first_missing(o.memory.as_ref()), Some("r1"));
        }
        // Written back, the recall cells are empty, and read back as None.
        write_demos_csv(&path, &old).unwrap();
        assert_eq!(read_demos_csv(&path).unwrap(), old);
    }

    #[test]
    fn bad_recall_columns_are_errors_naming_file_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.csv");
        let paper = "m,0,0,1,1,1,1,1,1,1,1,0,0,3";
        let zeros = vec!["0"; 25].join(",");
        // Only some of the recall columns in the header.
        let header = DEMO_HEADER[..RECALL_COLUMN + 3].join(",");
        std::fs::write(&bad, format!("{header}\n{paper},8,0,2,0,0,0\n")).unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:1") && e.contains("lacks v4,v5"), "{e}");
        // Recall columns without prev, visits.
        let mut names: Vec<&str> = DEMO_HEADER.to_vec();
        names.retain(|n| *n != "prev" && *n != "visits");
        std::fs::write(&bad, format!("{}\n{paper},2,{zeros}\n", names.join(","))).unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:1") && e.contains("not prev, visits"), "{e}");
        // A bad cell, an empty cell among filled ones, recall without memory.
        let full = DEMO_HEADER.join(",");
        let mut cells = vec!["0"; 25];
        cells[9] = "-1";
        std::fs::write(&bad, format!("{full}\n{paper},8,0,2,{zeros}\n{paper},8,0,2,{}\n", cells.join(",")))
            .unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:3") && e.contains("r2 = \"-1\""), "{e}");
        cells[9] = "";
        std::fs::write(&bad, format!("{full}\n{paper},8,0,2,{}\n", cells.join(","))).unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:2") && e.contains("r2"), "{e}");
        std::fs::write(&bad, format!("{full}\n{paper},,,2,{zeros}\n")).unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:2") && e.contains("prev, visits are empty"), "{e}");
        // All well: the counts land in their fields.
        let counts: Vec<String> = (0..25).map(|i| i.to_string()).collect();
        std::fs::write(&bad, format!("{full}\n{paper},8,1,2,{}\n", counts.join(","))).unwrap();
        let m = read_demos_csv(&bad).unwrap()[0].memory.unwrap();
        let r = m.recall.unwrap();
        assert_eq!((r.neighbour_visits[0], r.free_run[0], r.unknown[7], r.stall), (0, 8, 23, 24));
    }
}
