//! Any bytes as a MovingAI `.scen` file (invalid UTF-8 replaced: the file reader refuses it
//! before parsing): the parser returns queries or an error, never panics; accepted queries have
//! non-negative cells and a finite, non-negative optimal length.
#![no_main]
use std::path::Path;

use lfdnav_core::io::movingai::parse_scen;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = &*String::from_utf8_lossy(data);
    if let Ok(queries) = parse_scen(text, Path::new("fuzz.scen")) {
        for q in &queries {
            assert!(q.start.x >= 0 && q.start.y >= 0 && q.goal.x >= 0 && q.goal.y >= 0);
            assert!(q.optimal_length.is_finite() && q.optimal_length >= 0.0);
        }
    }
});
