//! End-to-end: a robot with a size on real ROS maps, metric coordinates, unknown cells, and
//! resampling a floor plan for the paper's policy.

use std::path::PathBuf;

use lfdnav_tests::{fails_cleanly, json, run, stdout, workspace_root};

fn ros(name: &str) -> String {
    let p: PathBuf =
        workspace_root().join("crates/lfdnav-core/tests/data/ros").join(name).join(format!("{name}.yaml"));
    p.to_str().unwrap().to_string()
}

#[test]
fn expert_in_metres_with_a_robot_radius() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let depot = ros("depot");
    let query = |radius: &str| {
        json(&run(
            dir,
            &[
                "expert",
                "--map",
                &depot,
                "--from-m",
                "2,2",
                "--to-m",
                "27,12",
                "--robot-radius",
                radius,
                "--json",
            ],
        ))
    };
    let point = query("0");
    let sized = query("0.3m");
    assert_eq!(sized["robot_radius"], 6.0);
    assert_eq!(
        (sized["sx"].as_i64(), sized["sy"].as_i64()),
        (Some(40), Some(266)),
        "row 0 is the top: y 2 m is near the bottom"
    );
    assert_eq!(sized["start_m"], serde_json::json!([2.025, 2.025]));
    let (l, lm) = (sized["length"].as_f64().unwrap(), sized["length_m"].as_f64().unwrap());
    assert!((lm - 0.05 * l).abs() < 1e-9);
    assert!(l >= point["length"].as_f64().unwrap(), "a wider robot never finds a shorter path");
    let path_m = sized["path_m"].as_array().unwrap();
    assert_eq!(path_m.len(), sized["path"].as_array().unwrap().len());
    assert_eq!(path_m[0], sized["start_m"]);
    // Every cell of the sized path is more than 6 cells from every obstacle, checked against
    // the map itself (read independently of the planner).
    let map = lfdnav_core::io::load_map(&depot).unwrap();
    let blocked: Vec<(i64, i64)> =
        map.iter_cells().filter(|&c| map.is_blocked(c)).map(|c| (c.x as i64, c.y as i64)).collect();
    for c in sized["path"].as_array().unwrap() {
        let (x, y) = (c[0].as_i64().unwrap(), c[1].as_i64().unwrap());
        assert!(blocked.iter().all(|&(bx, by)| (bx - x).pow(2) + (by - y).pow(2) > 36), "({x}, {y})");
        assert!(x > 6 && y > 6 && x < 604 - 7 && y < 307 - 7, "({x}, {y}) too close to the edge");
    }
    // A start next to a wall: free for the point robot, not for the sized one.
    let o = run(
        dir,
        &["expert", "--map", &depot, "--from-m", "0.32,2", "--to-m", "27,12", "--robot-radius", "0.3m"],
    );
    fails_cleanly(
        &o,
        "--from: start (6, 266) is within the robot radius (6 cells) of an obstacle or the map's edge",
    );
    fails_cleanly(
        &run(dir, &["expert", "--map", &depot, "--from", "40,266", "--to", "50,50", "--robot-radius", "20m"]),
        "blocks every cell",
    );
    fails_cleanly(
        &run(dir, &["expert", "--map", &depot, "--from-m", "-5,2", "--to-m", "27,12"]),
        "is outside the 604x307 map",
    );
    let png = workspace_root().join("maps/validation/easy_01.png");
    let png = png.to_str().unwrap();
    fails_cleanly(
        &run(dir, &["expert", "--map", png, "--from", "2,2", "--to", "9,9", "--robot-radius", "0.1m"]),
        "has no resolution",
    );
    fails_cleanly(
        &run(dir, &["expert", "--map", png, "--from-m", "2,2", "--to-m", "9,9"]),
        "has no resolution",
    );
    fails_cleanly(
        &run(dir, &["expert", "--map", png, "--from", "2,2", "--to", "9,9", "--robot-radius", "-1"]),
        "'-1' for '--robot-radius",
    );
}

#[test]
fn maps_show_reports_unknown_cells_and_the_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let tb3 = ros("tb3_sandbox");
    let blocked = json(&run(dir, &["maps", "show", &tb3, "--out", "b.png", "--json"]));
    let free = json(&run(dir, &["maps", "show", &tb3, "--out", "f.png", "--unknown", "free", "--json"]));
    assert_eq!(
        (blocked["unknown_cells"].as_u64(), blocked["blocked"].as_u64()),
        (Some(138683), Some(139553))
    );
    assert_eq!((free["unknown"].as_str(), free["blocked"].as_u64()), (Some("free"), Some(870)));
    assert_eq!(blocked["frame"]["resolution"], 0.05);
    let line = stdout(&run(dir, &["maps", "show", &tb3, "--out", "b.png", "--robot-radius", "0.105m"]));
    assert!(line.contains("138683 unknown (blocked); robot radius 2.1 cells"), "{line}");
}

#[test]
fn resampled_floor_plan_runs_the_papers_policy() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let plan = dir.join("plan");
    std::fs::create_dir_all(&plan).unwrap();
    // Routes in metres on the fine map; the resampled map keeps the frame.
    std::fs::write(
        dir.join("fine_routes.csv"),
        "map,sx_m,sy_m,gx_m,gy_m\ndepot.yaml,2,2,10,12\ndepot.yaml,5,13,12,2\n",
    )
    .unwrap();
    let r = json(&run(
        dir,
        &[
            "maps",
            "resample",
            &ros("depot"),
            "--cell-size",
            "0.25m",
            "--out",
            "plan/depot_025.yaml",
            "--routes",
            "fine_routes.csv",
            "--routes-out",
            "plan/routes.csv",
            "--json",
        ],
    ));
    assert_eq!(
        (r["factor"].as_u64(), r["width"].as_u64(), r["height"].as_u64()),
        (Some(5), Some(121), Some(62))
    );
    assert_eq!(r["origin"], serde_json::json!([0.0, 0.0, 0.0]));
    // (2, 2) m is fine cell (40, 266); with 3 fine rows of padding above the map's top edge it
    // lies in coarse cell (40 / 5, (266 + 3) / 5) = (8, 53), whose centre is (2.125, 2.125) m.
    assert_eq!(
        std::fs::read_to_string(plan.join("routes.csv")).unwrap(),
        "map,sx,sy,gx,gy,heading\ndepot_025.yaml,8,53,40,13,\ndepot_025.yaml,20,9,48,53,\n"
    );
    fails_cleanly(
        &run(dir, &["maps", "resample", &ros("depot"), "--cell-size", "0.12m", "--out", "plan/x.yaml"]),
        "whole number of cells",
    );
    assert!(!plan.join("x.yaml").exists() && !plan.join("x.pgm").exists());
    // The expert drives the coarse map (eval's expert row needs no model).
    let small = lfdnav_core::OccupancyGrid::new(12, 12);
    let train = dir.join("train");
    std::fs::create_dir_all(&train).unwrap();
    lfdnav_core::io::png::write_png(train.join("open.png"), &small).unwrap();
    std::fs::write(
        train.join("routes.csv"),
        "map,sx,sy,gx,gy\nopen.png,1,1,10,10\nopen.png,10,1,1,10\nopen.png,1,10,10,3\n",
    )
    .unwrap();
    json(&run(dir, &["demos", "--maps", train.to_str().unwrap(), "--out", "d.csv", "--json"]));
    json(&run(
        dir,
        &[
            "train",
            "--data",
            "d.csv",
            "--model",
            "rf",
            "--set",
            "n_estimators=3",
            "--out",
            "rf.json",
            "--json",
        ],
    ));
    let e = json(&run(
        dir,
        &[
            "eval",
            "--model",
            "rf.json",
            "--maps",
            plan.to_str().unwrap(),
            "--robot-radius",
            "0",
            "--render",
            "renders",
            "--render-on",
            &ros("depot"),
            "--json",
        ],
    ));
    assert_eq!(e["episodes"], 2);
    let first = &e["models"][0]["episodes"][0];
    assert_eq!(first["endpoints_m"], serde_json::json!([2.125, 2.125, 10.125, 12.125]));
    let (l, lm) = (first["length"].as_f64().unwrap(), first["length_m"].as_f64().unwrap());
    assert!((lm - 0.25 * l).abs() < 1e-9, "{first}");
    assert_eq!(e["expert"]["tr"], 100.0);
    // The sensor-only baselines drive the same coarse floor plan, with its path lengths in metres.
    for policy in ["replan", "bug2"] {
        let b = json(&run(dir, &["eval", "--policy", policy, "--maps", plan.to_str().unwrap(), "--json"]));
        let row = &b["models"][0];
        assert_eq!((row["name"].as_str(), row["kind"].as_str()), (Some(policy), Some("baseline")), "{b}");
        assert_eq!(row["outcomes"]["collision"], 0, "{policy} never collides: {b}");
        if policy == "replan" {
            assert_eq!(row["tr"], 100.0, "{b}");
        }
        assert!(row["episodes"][0]["length_m"].as_f64().is_some(), "{b}");
    }
    let mut renders: Vec<String> = std::fs::read_dir(dir.join("renders"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".lfdnav-folder")
        .collect();
    renders.sort();
    assert_eq!(
        renders,
        [
            "RF_000_depot_025.png",
            "RF_000_depot_025_fine.png",
            "RF_001_depot_025.png",
            "RF_001_depot_025_fine.png"
        ]
    );
    let fine = lfdnav_core::io::png::read_png(dir.join("renders/RF_000_depot_025_fine.png")).unwrap();
    assert_eq!(fine.width(), 604 * 2, "drawn on the 0.05 m map at 2 px a cell");
    // Routes in metres need a map with a resolution.
    std::fs::write(train.join("routes.csv"), "map,sx_m,sy_m,gx_m,gy_m\nopen.png,1,1,10,10\n").unwrap();
    fails_cleanly(
        &run(dir, &["demos", "--maps", train.to_str().unwrap(), "--out", "m.csv"]),
        "routes.csv:2: the route is in metres",
    );
    assert!(!dir.join("m.csv").exists());
}

#[test]
fn demonstrations_for_a_sized_robot() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let maps = dir.join("m");
    std::fs::create_dir_all(&maps).unwrap();
    // A 24 x 16 room with a wall from the top; the gap below it is 5 cells high.
    let mut g = lfdnav_core::OccupancyGrid::new(24, 16);
    g.fill_rect(11, 0, 12, 10, true);
    lfdnav_core::io::png::write_png(maps.join("room.png"), &g).unwrap();
    std::fs::write(maps.join("routes.csv"), "map,sx,sy,gx,gy\nroom.png,4,4,19,4\n").unwrap();
    let m = maps.to_str().unwrap();
    let rows = |radius: &str| {
        let d =
            json(&run(dir, &["demos", "--maps", m, "--out", "d.csv", "--robot-radius", radius, "--json"]));
        d["rows"].as_u64().unwrap()
    };
    let (point, sized) = (rows("0"), rows("2"));
    assert!(
        sized > point,
        "the sized robot keeps 2 cells off the wall's end: a longer way ({sized} vs {point} rows)"
    );
    // Radius 3 closes the gap below the wall (rows 11..15 are 5 cells; the centre needs 3 on each side).
    fails_cleanly(
        &run(dir, &["demos", "--maps", m, "--out", "x.csv", "--robot-radius", "3"]),
        "routes.csv:2: goal (19, 4) cannot be reached from start (4, 4) on map room.png",
    );
    assert!(!dir.join("x.csv").exists());
    fails_cleanly(
        &run(dir, &["demos", "--robot-radius", "1"]),
        "the radius applies to a folder given with `--maps`",
    );
}
