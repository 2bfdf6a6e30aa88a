//! Tests of the figures: each is a real picture of its data.

use super::lines::tick_label;
use super::*;

#[test]
fn tick_labels_have_no_float_noise() {
    assert_eq!(tick_label(0.05 + 0.1), "0.15");
    assert_eq!(0.05f64 + 0.1, 0.15000000000000002, "the noise the label drops");
    assert_eq!(tick_label(0.2), "0.2");
    assert_eq!(tick_label(-0.0), "0");
    assert_eq!(tick_label(12.5), "12.5");
}

/// Decodes a PNG and checks its size and that it is not one colour.
pub(crate) fn assert_real_png(path: &Path, min_w: u32, min_h: u32) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    assert!(
        img.width() >= min_w && img.height() >= min_h,
        "{}: {}x{}",
        path.display(),
        img.width(),
        img.height()
    );
    let first = *img.get_pixel(0, 0);
    let other = img.pixels().filter(|p| **p != first).count();
    assert!(other > (img.width() * img.height() / 100) as usize, "{}: nearly one colour", path.display());
}

#[test]
fn charts_write_png_files() {
    let dir = tempfile::tempdir().unwrap();
    let cats = vec!["RF".to_string(), "XGB".to_string()];
    let s = vec![Series { name: "accuracy".into(), values: vec![95.0, 94.0] }];
    let p = dir.path().join("bars.png");
    grouped_bars(&p, "t", "%", &cats, &s, Some(100.0)).unwrap();
    assert_real_png(&p, 640, 400);
    let p = dir.path().join("lines.png");
    lines(
        &p,
        "t",
        "round",
        "TR %",
        &[0.0, 1.0, 2.0],
        &[Series { name: "RF".into(), values: vec![50.0, 80.0, 99.0] }],
    )
    .unwrap();
    assert_real_png(&p, 640, 400);
    let p = dir.path().join("hbars.png");
    let panel = BarPanel {
        title: "base".into(),
        categories: cats.clone(),
        series: vec![s[0].clone(), Series { name: "F1".into(), values: vec![90.0, f64::NAN] }],
        paper: vec![Series { name: "accuracy".into(), values: vec![95.4, f64::NAN] }],
    };
    let chart = BarChart {
        title: "t".into(),
        value_desc: "%".into(),
        range: percent_range([95.0, 94.0, 90.0]),
        panels: vec![panel.clone(), panel],
        means: MeanLines::PerSeries,
        digits: 1,
        paper_label: "paper".into(),
    };
    bar_chart(&p, &chart).unwrap();
    assert_real_png(&p, 1000, 300);
    let p = dir.path().join("sheet.png");
    let panel = MapPanel {
        title: "m".into(),
        width: 4,
        height: 4,
        blocked: (0..16).map(|i| i == 1).collect(),
        paths: vec![MapPath {
            cells: vec![(0, 0), (1, 1), (2, 2)],
            colour: PALETTE[1],
            alpha: 0.4,
            width: 8,
        }],
        markers: vec![MapMarker { cell: (2, 2), mark: Mark::Bar(RED), label: "G".into() }],
        note: String::new(),
    };
    let empty = MapPanel { width: 0, height: 0, blocked: vec![], note: "none".into(), ..panel.clone() };
    map_sheet(&p, "sheet", &[panel, empty], 2, &[("expert".into(), Mark::Line(PALETTE[1], 0.4, 8))]).unwrap();
    assert_real_png(&p, 800, 400);
    // Only the figures: no temporary file left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
}

#[test]
fn percent_ranges_show_the_differences() {
    assert_eq!(percent_range([91.0, 95.5]), (85.0, 100.0));
    assert_eq!(percent_range([12.0, 95.5]), (0.0, 100.0));
    assert_eq!(percent_range([f64::NAN]), (0.0, 100.0));
    assert_eq!(percent_range([99.9]), (95.0, 100.0));
}

/// The right end of the bars drawn in `colour` on each pixel row, top to bottom (rows without it
/// left out): the bars' ends as drawn.
fn bar_ends(path: &Path, colour: RGBColor) -> Vec<u32> {
    let img = image::open(path).unwrap().to_rgb8();
    let want = image::Rgb([colour.0, colour.1, colour.2]);
    let mut ends: Vec<u32> = Vec::new();
    let mut last_row_had = false;
    for y in 0..img.height() {
        let xs: Vec<u32> = (0..img.width()).filter(|&x| *img.get_pixel(x, y) == want).collect();
        // A bar is a run of at least 20 pixels of its colour on a row (the legend's swatch is shorter).
        let row = xs.len() >= 20;
        if row && !last_row_had {
            ends.push(*xs.last().unwrap());
        }
        last_row_had = row;
    }
    ends
}

#[test]
fn bar_ends_stand_where_their_values_are() {
    // Three bars of one series on a 0..100 axis: their lengths must be in the ratio of their
    // values, whatever the layout around them.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tr.png");
    let values = [20.0, 40.0, 80.0];
    let chart = BarChart {
        title: "TR per model".into(),
        value_desc: "TR %".into(),
        range: (0.0, 100.0),
        panels: vec![BarPanel {
            title: "base".into(),
            categories: vec!["a".into(), "b".into(), "c".into()],
            series: vec![Series { name: "TR".into(), values: values.to_vec() }],
            paper: vec![],
        }],
        means: MeanLines::None,
        digits: 1,
        paper_label: String::new(),
    };
    bar_chart(&p, &chart).unwrap();
    let ends = bar_ends(&p, PALETTE[0]);
    assert_eq!(ends.len(), 3, "one bar per category: {ends:?}");
    let (e20, e40, e80) = (ends[0] as f64, ends[1] as f64, ends[2] as f64);
    // x = x0 + k·value: the 80 bar is twice the 40 bar, so x0 = 2·e40 − e80, and the 20 bar
    // ends half-way between x0 and the 40 bar's end.
    let x0 = 2.0 * e40 - e80;
    assert!(e80 - x0 > 100.0, "bars of visible length: {ends:?}");
    assert!((e20 - (x0 + (e40 - x0) / 2.0)).abs() <= 2.0, "the 20 % bar: {ends:?}");
}
