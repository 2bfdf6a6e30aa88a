//! Any bytes as a demonstrations CSV: the reader returns rows or an error, never panics;
//! accepted rows have finite features and survive a write → read round trip.
#![no_main]
use std::path::Path;

use lfdnav_core::demos::{parse_demos_csv, write_demos_to};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(rows) = parse_demos_csv(data, Path::new("fuzz.csv")) {
        assert!(rows.iter().all(|r| r.features.iter().all(|f| f.is_finite())));
        let bytes = write_demos_to(Vec::new(), &rows, Path::new("again.csv")).expect("rows encode");
        let back = parse_demos_csv(&bytes[..], Path::new("again.csv")).expect("our own CSV parses");
        assert_eq!(back, rows);
    }
});
