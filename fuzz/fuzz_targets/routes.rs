//! Any bytes: the routes CSV parser returns records or an error, never panics; accepted records
//! survive a write → read round trip.
#![no_main]
use lfdnav_core::routes_file::{encode_routes, parse_routes, RouteRecord};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(rows) = parse_routes(data, "fuzz.csv") {
        let records: Vec<RouteRecord> = rows.into_iter().map(|r| r.record).collect();
        let bytes = encode_routes(&records).expect("records encode");
        let back: Vec<RouteRecord> = parse_routes(&bytes, "again.csv")
            .expect("our own CSV parses")
            .into_iter()
            .map(|r| r.record)
            .collect();
        assert_eq!(back, records);
    }
});
