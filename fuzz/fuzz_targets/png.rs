//! Any bytes: the image reader returns a grid or an error, never panics; a grid it returns
//! survives a write → read round trip.
#![no_main]
use lfdnav_core::io::png::{encode_png, parse_png};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(grid) = parse_png(data, "fuzz.png") {
        let bytes = encode_png(&grid).expect("a decoded grid encodes");
        assert_eq!(parse_png(&bytes, "again.png").expect("our own PNG decodes"), grid);
    }
});
