//! Reading feature tables from CSV by column name: the columns of a feature set (`d1..d8,gr,dg,dr`,
//! then its memory columns, e.g. `prev,visits` for the memory set) and, for training, `action`.

use std::path::Path;

use crate::error::{invalid, Context, Result};
use crate::N_ACTIONS;
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::observe::GR;
use lfdnav_ml::Dataset;

/// Rows of a feature set's features, and the `action` column when asked for.
#[derive(Debug, Clone)]
pub struct Table {
    /// The feature set read.
    pub set: FeatureSet,
    /// Row-major features, `set.len()` per row.
    pub features: Vec<f32>,
    /// One label per row (only when read with labels).
    pub labels: Option<Vec<u32>>,
}

impl Table {
    /// As an ml data set (labels required, finite features).
    pub fn dataset(&self, path: &Path) -> Result<Dataset> {
        let labels = self.labels.clone().context_with(|| format!("{}: no action column", path.display()))?;
        Dataset::new(self.features.clone(), self.set.len(), labels, N_ACTIONS)
            .context_with(|| format!("{}: not a valid training table", path.display()))
    }

    /// The first sonar reading (`d1..d8`) outside `0..=range` cells, as its CSV line, column
    /// name and value: below 0 no distance, above `range` a row sensed with a longer range
    /// (readings are capped at the range). A missing value (`NaN`) is not outside.
    pub fn reading_outside(&self, range: f32) -> Option<(usize, &'static str, f32)> {
        let names = self.set.names();
        self.features.chunks(self.set.len()).enumerate().find_map(|(i, row)| {
            let c = row[..GR].iter().position(|&v| v > range || v < 0.0)?;
            Some((i + 2, names[c], row[c]))
        })
    }

    /// Checks that every sonar reading is within `0..=range` cells ([`Table::reading_outside`]);
    /// `limit` names the range in the error (`--sonar-range 5`), which names `path`, the line
    /// and the column.
    pub fn check_readings_within(&self, range: f32, path: &Path, limit: &str) -> Result<()> {
        match self.reading_outside(range) {
            Some((line, name, v)) if v < 0.0 => invalid!(
                "{}:{line}: column {name}: {v} is below 0: a sonar reading is a distance in cells",
                path.display()
            ),
            Some((line, name, v)) => invalid!(
                "{}:{line}: column {name}: {v} is beyond {limit}: these rows were sensed with a longer \
                 sonar range",
                path.display()
            ),
            None => Ok(()),
        }
    }
}

/// Reads the columns of `set` from `path`. Columns are found by name (others ignored). With
/// `labels`, the `action` column must hold whole numbers 0..7 and features must be finite;
/// without, `NaN` (or an empty cell) is allowed as a missing value.
pub fn read_table(path: &Path, labels: bool, set: FeatureSet) -> Result<Table> {
    let file = lfdnav_core::io::open_input(path, lfdnav_core::io::MAX_DEMOS_CSV_BYTES)
        .context_with(|| format!("cannot read {}", path.display()))?;
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(file);
    let header =
        rdr.headers().context_with(|| format!("{}:1: cannot read the header", path.display()))?.clone();
    let find = |name: &str| header.iter().position(|h| h == name);
    let names = set.names();
    let mut cols = Vec::with_capacity(names.len());
    let missing: Vec<&str> = names.iter().copied().filter(|n| find(n).is_none()).collect();
    if !missing.is_empty() {
        let hint = if set.is_memoryless() {
            String::new()
        } else {
            format!(
                "; demonstrations written before the memory columns existed have no {}: rerun \
                 `lfdnav demos`",
                missing.join(",")
            )
        };
        invalid!(
            "{}:1: missing column(s) {} (the {set} feature set needs {}){hint}",
            path.display(),
            missing.join(", "),
            names.join(",")
        );
    }
    for n in names {
        cols.push(find(n).expect("checked above"));
    }
    let action_col = if labels {
        Some(find("action").context_with(|| format!("{}:1: missing column action", path.display()))?)
    } else {
        None
    };
    let mut features = Vec::new();
    let mut ys = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.context_with(|| format!("{}:{line}: malformed CSV row", path.display()))?;
        for (&c, name) in cols.iter().zip(names) {
            let cell = rec.get(c).unwrap_or("");
            let v: f32 = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f32::NAN
            } else {
                cell.parse().ok().context_with(|| {
                    format!("{}:{line}: column {name}: `{cell}` is not a number", path.display())
                })?
            };
            if labels && !v.is_finite() {
                invalid!("{}:{line}: column {name}: `{cell}` is not a finite number (training data needs every feature)", path.display());
            }
            features.push(v);
        }
        if let Some(c) = action_col {
            let cell = rec.get(c).unwrap_or("");
            let a: u32 =
                cell.parse().ok().filter(|&a: &u32| (a as usize) < N_ACTIONS).context_with(|| {
                    format!("{}:{line}: column action: `{cell}` is not an action 0..7", path.display())
                })?;
            ys.push(a);
        }
    }
    if features.is_empty() {
        invalid!("{}: no data rows", path.display());
    }
    Ok(Table { set, features, labels: labels.then_some(ys) })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.csv");
        std::fs::write(&p, text).unwrap();
        (d, p)
    }

    #[test]
    fn columns_by_name_extra_ignored() {
        let (_d, p) = write("action,x,dr,dg,gr,d8,d7,d6,d5,d4,d3,d2,d1\n3,9,11,10,9,8,7,6,5,4,3,2,1\n");
        let t = read_table(&p, true, FeatureSet::Paper).unwrap();
        assert_eq!(t.features, (1..=11).map(|v| v as f32).collect::<Vec<_>>());
        assert_eq!(t.labels.unwrap(), vec![3]);
        // The memory set needs prev,visits; an old file without them is refused by name.
        let e = format!("{:#}", read_table(&p, true, FeatureSet::Memory).unwrap_err());
        assert!(e.contains("missing column(s) prev, visits") && e.contains("lfdnav demos"), "{e}");
        let e = format!("{:#}", read_table(&p, true, FeatureSet::Stall).unwrap_err());
        assert!(e.contains("t.csv:1: missing column(s) stall (the stall feature set needs"), "{e}");
    }

    #[test]
    fn memory_columns_come_after_the_paper_ones() {
        let (_d, p) =
            write("visits,prev,action,dr,dg,gr,d8,d7,d6,d5,d4,d3,d2,d1\n2,8,3,11,10,9,8,7,6,5,4,3,2,1\n");
        let t = read_table(&p, true, FeatureSet::Memory).unwrap();
        let mut want: Vec<f32> = (1..=11).map(|v| v as f32).collect();
        want.extend([8.0, 2.0]);
        assert_eq!(t.features, want);
        let d = t.dataset(&p).unwrap();
        assert_eq!(d.n_features(), 13);
        assert_eq!(read_table(&p, true, FeatureSet::Paper).unwrap().dataset(&p).unwrap().n_features(), 11);
    }

    #[test]
    fn readings_beyond_the_range_are_found_by_line_and_column() {
        let header = lfdnav_core::observe::FEATURE_NAMES.join(",");
        let (_d, p) = write(&format!("{header}\n1,2,3,4,5,5,5,5,0,9,1\n1,2,3,4,5,5.5,5,5,0,9,1\n"));
        let t = read_table(&p, false, FeatureSet::Paper).unwrap();
        assert_eq!(t.reading_outside(5.0), Some((3, "d6", 5.5)));
        assert_eq!(t.reading_outside(5.5), None, "dg (9) is no reading");
        t.check_readings_within(10.0, &p, "--sonar-range 10").unwrap();
        let e = t.check_readings_within(5.0, &p, "--sonar-range 5").unwrap_err().to_string();
        assert!(e.ends_with(":3: column d6: 5.5 is beyond --sonar-range 5: these rows were sensed with a longer sonar range"), "{e}");
        assert!(e.contains(&p.display().to_string()), "{e}");
        // Both sides: a negative reading is refused whatever the range.
        let (_d, p) = write(&format!("{header}\n1,2,3,4,5,5,5,5,0,9,1\n1,2,-0.5,4,5,5,5,5,0,9,1\n"));
        let t = read_table(&p, false, FeatureSet::Paper).unwrap();
        assert_eq!(t.reading_outside(10.0), Some((3, "d3", -0.5)));
        let e = t.check_readings_within(10.0, &p, "--sonar-range 10").unwrap_err().to_string();
        assert!(e.ends_with(":3: column d3: -0.5 is below 0: a sonar reading is a distance in cells"), "{e}");
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let head = "d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,action\n";
        let (_d, p) = write(&format!("{head}1,1,1,1,1,1,1,1,0,0,5,0\n1,1,1,1,x,1,1,1,0,0,5,0\n"));
        let e = format!("{:#}", read_table(&p, true, FeatureSet::Paper).unwrap_err());
        assert!(e.contains("t.csv:3: column d5"), "{e}");
        let (_d, p) = write(&format!("{head}1,1,1,1,1,1,1,1,0,0,5,9\n"));
        assert!(format!("{:#}", read_table(&p, true, FeatureSet::Paper).unwrap_err())
            .contains(":2: column action"));
        let (_d, p) = write("d1,d2\n1,2\n");
        assert!(format!("{:#}", read_table(&p, false, FeatureSet::Paper).unwrap_err())
            .contains("missing column(s) d3"));
        let (_d, p) = write(&format!("{head}1,1,1,1,NaN,1,1,1,0,0,5,0\n"));
        assert!(read_table(&p, true, FeatureSet::Paper).is_err());
        assert!(read_table(&p, false, FeatureSet::Paper).unwrap().features[4].is_nan());
    }
}
