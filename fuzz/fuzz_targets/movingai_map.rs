//! Any bytes as a MovingAI `.map` file (invalid UTF-8 replaced: the file reader refuses it before
//! parsing): the parser returns a grid or an error, never panics; an accepted grid survives a
//! write → read round trip.
#![no_main]
use std::path::Path;

use lfdnav_core::io::movingai::{format_map, parse_map};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = &*String::from_utf8_lossy(data);
    if let Ok(grid) = parse_map(text, Path::new("fuzz.map")) {
        let again = parse_map(&format_map(&grid), Path::new("again.map")).expect("our own map parses");
        assert_eq!(again, grid);
    }
});
