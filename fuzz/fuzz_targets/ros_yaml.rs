//! Any bytes: the ROS map YAML parser returns settings or an error, never panics; accepted
//! settings satisfy the documented invariants.
#![no_main]
use lfdnav_core::io::ros::parse_ros_yaml;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(info) = parse_ros_yaml(data, "fuzz.yaml") {
        assert!(info.resolution > 0.0 && info.resolution.is_finite());
        assert!((0.0..=1.0).contains(&info.free_thresh) && (0.0..=1.0).contains(&info.occupied_thresh));
        assert!(info.free_thresh < info.occupied_thresh);
        assert!(info.origin.iter().all(|v| v.is_finite()));
        assert!(!info.image.as_os_str().is_empty());
    }
});
