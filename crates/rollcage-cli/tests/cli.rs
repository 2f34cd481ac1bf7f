//! The `rollcage` binary end to end: every built-in scenario shows the behaviour it
//! exists for, bad input gets one located message and exit code 2, nothing panics.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The bytes of padded standard base64 (what `rollcage view` writes), decoded as the
/// browser's `atob` decodes it, written here so that the test does not share the
/// encoder's code.
fn from_base64(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    } as u32;
    assert_eq!(s.len() % 4, 0, "padded base64");
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    for quad in s.as_bytes().chunks(4) {
        let pad = quad.iter().filter(|&&c| c == b'=').count();
        let n = quad[..4 - pad]
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, &c)| n | value(c) << (18 - 6 * k));
        out.extend_from_slice(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

fn rollcage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rollcage"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rollcage-cli-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Runs a built-in scenario and returns its summaries by vehicle name.
fn summaries(name: &str) -> Vec<Value> {
    let out = rollcage(&["run", name, "--quiet", "--json", "-"]);
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    v.as_array().unwrap().clone()
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

fn vehicle<'a>(all: &'a [Value], name: &str) -> &'a Value {
    all.iter().find(|v| v["name"] == name).unwrap()
}

const G: f64 = 9.80665;

#[test]
fn the_demo_car_jumps_off_the_ramp_and_lands_upright() {
    let s = &summaries("demo")[0];
    // Ballistic estimate: 20 m/s up an 8.5 degree ramp leaves at vz = 2.96 m/s from 1.2 m
    // high, so the body flies (vz + sqrt(vz^2 + 2 g h)) / g = 0.88 s; the wheels droop
    // and touch down before the body's centre would, so accept 0.4-1.0 s.
    let flight = f(s, "longest_airborne_s");
    assert!((0.4..=1.0).contains(&flight), "flight {flight} s");
    assert_eq!(s["rolled_over"], false);
    assert!(f(s, "max_tilt_deg") < 30.0);
    assert!(
        s["stopping_distance_m"].is_number(),
        "it brakes to a stop after landing"
    );
}

#[test]
fn the_suv_rolls_over_in_the_j_turn() {
    let s = &summaries("rollover")[0];
    assert_eq!(s["rolled_over"], true, "{s}");
    assert!(f(s, "max_tilt_deg") > 90.0);
}

#[test]
fn parked_cars_stay_put_on_a_15_degree_slope() {
    let all = summaries("parking_slope");
    for name in ["uphill", "across"] {
        let s = vehicle(&all, name);
        // Once settled (second half of the 10 s run) a parked car must not creep: the
        // brake and slope friction hold it statically (measured: nanometres), so 0.1 mm
        // in 5 s is already a failure of the hold, not rounding.
        let creep = f(s, "last_half_displacement_m");
        assert!(creep < 1e-4, "{name} crept {creep} m");
        // Spawned aligned with the slope, it settles by millimetres, not metres.
        assert!(f(s, "displacement_m") < 0.05, "{name}: {s}");
        assert_eq!(s["rolled_over"], false);
    }
}

/// Stopping distance (m) of the sedan braked from `v0` (m/s) on friction `mu`: every
/// tyre saturates (brake capacity 1.5 g exceeds grip) and R5 caps its whole longitudinal
/// force, rolling resistance included, at mu * load, so m dv/dt = -mu m g - Kr v^2.
fn braked_stop(mu: f64, v0: f64) -> f64 {
    let p = rollcage::VehicleParams::sedan();
    let (m, k) = (p.mass, p.drag_constant);
    m / (2.0 * k) * (1.0 + k * v0 * v0 / (mu * m * G)).ln()
}

/// `d` against `ideal` with braking.rs's bounds: never shorter but for semi-implicit
/// Euler's v0 dt / 2 (dt = 1/240 s) and 0.2 % for the loads' overshoot while the body
/// dives; up to 3 % longer for the pitch transient at brake onset.
fn assert_braked_distance(what: &str, d: f64, ideal: f64, v0: f64) {
    let below = v0 / 240.0 / 2.0 + 0.002 * ideal;
    assert!(
        d >= ideal - below && d <= 1.03 * ideal,
        "{what}: stopped in {d} m, closed form {ideal} m"
    );
}

#[test]
fn ice_stops_about_the_friction_ratio_later_than_asphalt() {
    let all = summaries("braking_ice_vs_asphalt");
    let (a, i) = (vehicle(&all, "asphalt"), vehicle(&all, "ice"));
    let asphalt = f(a, "stopping_distance_m");
    let ice = f(i, "stopping_distance_m");
    // From the speed at brake onset (20 m/s less what 0.5 s of drag and rolling took):
    // 22.5 m on asphalt (mu 0.9), 194 m on ice (mu 0.1).
    let (va, vi) = (f(a, "brake_speed_mps"), f(i, "brake_speed_mps"));
    let (ideal_a, ideal_i) = (braked_stop(0.9, va), braked_stop(0.1, vi));
    assert_braked_distance("asphalt", asphalt, ideal_a, va);
    assert_braked_distance("ice", ice, ideal_i, vi);
    // The ratio: 9 = 0.9 / 0.1 but for drag, which shortens the long ice stop more
    // (8.64); within the two bands above, 3.5 %.
    let (ratio, ideal) = (ice / asphalt, ideal_i / ideal_a);
    assert!(
        (ratio / ideal - 1.0).abs() < 0.035,
        "ratio {ratio} ({ice} / {asphalt} m), closed forms {ideal}"
    );
}

#[test]
fn the_drive_over_the_jacksboro_dem_covers_its_route_on_its_wheels() {
    let s = &summaries("jacksboro_drive")[0];
    // The route is 960 m; following it with pure pursuit adds a few metres.
    let d = f(s, "distance_m");
    assert!((940.0..=1000.0).contains(&d), "distance {d} m");
    assert_eq!(s["rolled_over"], false);
    // The route's steepest cell is 8.5 degrees; body pitch follows it, plus a little.
    assert!(f(s, "max_pitch_deg") < 15.0, "{s}");
}

#[test]
fn step_steer_settles_near_the_targeted_lateral_acceleration() {
    let s = &summaries("step_steer")[0];
    // 0.04 of 0.6 rad lock = 0.024 rad at 22.22 m/s on a 2.825 m wheelbase. The model
    // steers neutrally (every tyre's lateral force is proportional to its load, so all
    // run at one slip angle and the turn radius is L / delta, cornering.rs), so the car
    // pulls v^2 delta / L = 4.19 m/s^2 = 0.427 g. 5 % below: the throttle is frozen at
    // the step, so the speed falls (22.2 to 21.9 m/s over the run, 3 % of v^2) while
    // the yaw builds up; 2 % above for the step response's overshoot.
    let p = rollcage::VehicleParams::sedan();
    let neutral = 22.22f64.powi(2) * 0.04 * p.max_steer_angle / p.wheelbase() / G;
    let ay = f(s, "max_lateral_accel_g");
    assert!(
        (0.95 * neutral..=1.02 * neutral).contains(&ay),
        "lateral {ay} g, neutral steer {neutral} g"
    );
    assert_eq!(s["rolled_over"], false);
}

#[test]
fn the_sedan_survives_the_fishhook() {
    let s = &summaries("fishhook")[0];
    // Static stability factor 1.44 exceeds mu = 0.9: it slides before it can roll.
    assert_eq!(s["rolled_over"], false, "{s}");
    assert!(f(s, "max_roll_deg") > 2.0, "it does lean: {s}");
}

#[test]
fn the_steady_state_circle_saturates_near_mu_g() {
    let s = &summaries("steady_state_circle")[0];
    // The speed rises until the tyres saturate: a_y -> mu g = 0.9 g on asphalt. As
    // rollcage-validate's skidpad: at most 1 % above (R5 caps every tyre at mu * load,
    // the loads sum to m g, 1 % for their dynamic overshoot); up to 6 % below, because
    // the front tyres that corner also drive (their friction circle), here with the
    // 0.25 m/s^2 ramp's extra 2.8 % of mu m g on top of the road load (the skidpad, at
    // 0.2 m/s^2, gets within 3.9 %).
    let mu = 0.9;
    let ay = f(s, "max_lateral_accel_g");
    assert!(
        (0.94 * mu..=1.01 * mu).contains(&ay),
        "lateral {ay} g, mu g = {mu} g"
    );
    // The matching speed on R = 40 m is sqrt(mu g R) = 18.8 m/s: 3 % below (the square
    // root of the 6 % above), 1 % above (once saturated the front tyres have no grip
    // left to drive with, so the speed stops rising).
    let v_lim = (mu * G * 40.0f64).sqrt();
    let v = f(s, "max_speed_mps");
    assert!(
        (0.97 * v_lim..=1.01 * v_lim).contains(&v),
        "max speed {v} m/s, sqrt(mu g R) = {v_lim} m/s"
    );
}

#[test]
fn coast_down_follows_the_drag_and_rolling_resistance_closed_form() {
    let s = &summaries("coast_down")[0];
    let p = rollcage::VehicleParams::sedan();
    // m dv/dt = -(Kr v^2 + c_rr m g)  =>  v(t) = sqrt(c/k) tan(atan(v0 sqrt(k/c)) - sqrt(k c) t / m)
    let (k, c, m) = (p.drag_constant, p.rolling_resistance * p.mass * G, p.mass);
    let v0: f64 = 25.0;
    let t = f(s, "duration_s");
    let expected = (c / k).sqrt() * ((v0 * (k / c).sqrt()).atan() - (k * c).sqrt() * t / m).tan();
    let got = f(s, "final_speed_mps");
    // 0.5 %, as driving.rs's coast-down: the integrator's error is far smaller
    // (measured 1e-5); the settling bounce at the start and the suspension's pitch
    // change the load split but not its sum.
    assert!(
        (got - expected).abs() < 0.005 * expected,
        "v({t}) = {got}, closed form {expected}"
    );
}

#[test]
fn the_schedule_accelerates_then_brakes_to_a_stop() {
    let s = &summaries("accelerate_brake")[0];
    // 8 s of full throttle from rest: F = mu E - c_rr m g against drag Kr v^2 gives
    // v(t) = sqrt(F / Kr) tanh(t sqrt(F Kr) / m) = 30.2 m/s (109 km/h). 0.5 % as
    // driving.rs's acceleration test (drag is in the closed form here).
    let p = rollcage::VehicleParams::sedan();
    let (m, k) = (p.mass, p.drag_constant);
    let force = 0.9 * p.tyre_grip * p.drive_force - p.rolling_resistance * m * G;
    let v8 = (force / k).sqrt() * (8.0 * (force * k).sqrt() / m).tanh();
    let v = f(s, "max_speed_mps");
    assert!(
        (v - v8).abs() < 0.005 * v8,
        "max {v} m/s, closed form {v8} m/s"
    );
    let vb = f(s, "brake_speed_mps");
    let d = f(s, "stopping_distance_m");
    assert_braked_distance("asphalt", d, braked_stop(0.9, vb), vb);
}

#[test]
fn the_buggy_crosses_the_procedural_hills_at_constant_speed() {
    let s = &summaries("procedural_hills")[0];
    // 30 s at 12 m/s is 360 m; the climbs and descents of +-3 m cost little.
    let d = f(s, "distance_m");
    assert!((330.0..=375.0).contains(&d), "distance {d} m");
    assert!(f(s, "max_speed_mps") < 14.0, "speed held: {s}");
}

#[test]
fn list_names_every_built_in_scenario() {
    let out = rollcage(&["list"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for (name, _) in rollcage_scenario::builtin::BUILTIN {
        assert!(text.contains(name), "{name} missing from list");
    }
}

#[test]
fn run_writes_telemetry_csv_and_both_plot_formats() {
    let csv = tmp("t.csv");
    let png = tmp("t.png");
    let svg = tmp("t.svg");
    for plot in [&png, &svg] {
        let out = rollcage(&[
            "run",
            "step_steer",
            "-q",
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            plot.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(std::fs::metadata(plot).unwrap().len() > 10_000);
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, rollcage_scenario::run::csv_header());
    // 5 s at 120 Hz (every 2nd step of 1/240 s): the t = 0 row plus 600.
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 601);
    assert!(rows.iter().all(|r| r.split(',').count() == header.len()));
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[1..4], b"PNG");
}

fn check_file(name: &str, text: &str) -> Output {
    let path = tmp(name);
    std::fs::write(&path, text).unwrap();
    rollcage(&["check", path.to_str().unwrap()])
}

const GOOD: &str = "name = \"x\"\nduration = 1.0\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.driver.coast_down]\n";

#[test]
fn a_long_step_without_record_hz_records_every_step_and_an_explicit_rate_above_1_over_dt_is_refused(
) {
    // dt = 0.025 s is allowed ([1e-6, 0.05]); the default rate (50 Hz) is faster than
    // one row per step, so it becomes 1/dt = 40 Hz instead of an error about a key the
    // file never wrote.
    let text = "name = \"slow\"\nduration = 0.5\ndt = 0.025\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.driver.coast_down]\n";
    let path = tmp("slow_dt.toml");
    std::fs::write(&path, text).unwrap();
    let out = rollcage(&["check", path.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = tmp("slow_dt.csv");
    let out = rollcage(&[
        "run",
        path.to_str().unwrap(),
        "-q",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 0.5 s of 0.025 s steps: the t = 0 row and one per step.
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 1 + 20);
    // A rate the file does set keeps its error, naming it.
    let out = check_file(
        "fast_record.toml",
        "name = \"x\"\nduration = 1.0\ndt = 0.025\nrecord_hz = 50\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.driver.coast_down]\n",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("fast_record.toml:4:1:"), "{err}");
    assert!(
        err.contains("`record_hz`: 50 must be > 0 and <= 1 / dt = 40 Hz"),
        "{err}"
    );
}

#[test]
fn a_npy_heightmap_with_a_huge_item_size_exits_2_with_one_line() {
    // Header of the review's repro: an item size whose product with the sample count
    // overflowed, then panicked slicing the data.
    let mut header =
        "{'descr': '<f4611686018427387904', 'fortran_order': False, 'shape': (2, 2), }".to_string();
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend_from_slice(&[0u8; 64]);
    std::fs::write(tmp("huge_item.npy"), bytes).unwrap();
    let out = check_file(
        "huge_item.toml",
        "name = \"x\"\nduration = 1.0\n[terrain.ground.heightfield]\nfile = \"huge_item.npy\"\ncell_size = 1.0\n[[vehicles]]\n[vehicles.driver.coast_down]\n",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("is not supported"), "{err}");
}

#[test]
fn malformed_scenarios_get_one_located_message_and_exit_code_2() {
    // (file text, line:col expected, words the message must contain)
    let cases: &[(&str, &str, &str)] = &[
        ("name = \"x\"\nduration = \"long\"\n", ":2:12:", "expected f64"),
        (
            "name = \"x\"\nduration = 1.0\n[terrain.ground.plain]\n",
            ":3:17:",
            "unknown variant `plain`",
        ),
        (
            "name = \"x\"\nduration = 1.0\n[terrain.ground.flat]\n[[vehicles]]\nspeeed = 3\n",
            ":5:1:",
            "speeed",
        ),
        (
            "name = \"x\"\nduration = 1.0\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.set]\nmass = -3\n[vehicles.driver.coast_down]\n",
            ":6:1:",
            "vehicles[0].set.mass",
        ),
        (
            "name = \"x\"\nduration = 1.0\n[terrain.ground.flat]\n[[vehicles]]\npreset = \"tank\"\n[vehicles.driver.coast_down]\n",
            ":5:1:",
            "sedan, suv, buggy",
        ),
        ("name = \"x\"\nduration = 1.0\ndt = 0.5\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.driver.coast_down]\n", ":3:1:", "dt"),
        ("name = [\n", ":2:1:", "expected `]`"),
    ];
    for (k, (text, at, words)) in cases.iter().enumerate() {
        let out = check_file(&format!("bad{k}.toml"), text);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {err}");
        assert_eq!(err.lines().count(), 1, "case {k}: one line: {err}");
        assert!(err.contains(&format!("bad{k}.toml{at}")), "case {k}: {err}");
        assert!(err.contains(words), "case {k}: {err}");
    }
    assert!(check_file("good.toml", GOOD).status.success());
}

#[test]
fn nasty_files_never_make_it_panic() {
    let huge = format!(
        "name = \"x\"\nduration = 1e300\n{}",
        &GOOD["name = \"x\"\nduration = 1.0\n".len()..]
    );
    let nasty: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), vec![]),
        ("binary".into(), vec![0xff, 0xfe, 0, 1, 2, 0x93]),
        ("huge_duration".into(), huge.into_bytes()),
        (
            "nan".into(),
            GOOD.replace("duration = 1.0", "duration = nan").into_bytes(),
        ),
        (
            "giant_grid".into(),
            GOOD.replace(
                "[terrain.ground.flat]",
                "[terrain.ground.procedural]\nseed = 1\nsamples = [100000, 100000]\ncell_size = 1.0\namplitude = 1.0\nwavelength = 10.0",
            )
            .into_bytes(),
        ),
        (
            "missing_heightmap".into(),
            GOOD.replace(
                "[terrain.ground.flat]",
                "[terrain.ground.heightfield]\nfile = \"nope.png\"\ncell_size = 1.0",
            )
            .into_bytes(),
        ),
        (
            "bad_schedule".into(),
            GOOD.replace(
                "[vehicles.driver.coast_down]",
                "[vehicles.driver.schedule]\nthrottle = [[1.0, 0.5], [0.5, 1.0]]",
            )
            .into_bytes(),
        ),
        (
            "one_waypoint".into(),
            GOOD.replace(
                "[vehicles.driver.coast_down]",
                "[vehicles.driver.path_follower]\nspeed = 5.0\nwaypoints = [[0.0, 0.0]]",
            )
            .into_bytes(),
        ),
        (
            "inverted_patch".into(),
            GOOD.replace(
                "[terrain.ground.flat]",
                "[terrain]\nground = { flat = {} }\n[[terrain.patches]]\nsurface = \"ice\"\nmin = [5.0, 5.0]\nmax = [0.0, 0.0]",
            )
            .into_bytes(),
        ),
        ("deep".into(), "a = ".bytes().chain(std::iter::repeat_n(b'[', 5000)).collect()),
    ];
    let garbage_png = tmp("nope.png");
    std::fs::write(&garbage_png, b"\x89PNG\r\n\x1a\ngarbage").unwrap();
    for (name, bytes) in nasty {
        let path = tmp(&format!("{name}.toml"));
        std::fs::write(&path, &bytes).unwrap();
        for cmd in ["check", "run"] {
            let out =
                rollcage(&[cmd, path.to_str().unwrap(), "-q"][..if cmd == "run" { 3 } else { 2 }]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{name} ({cmd}): {err}");
            assert!(!err.contains("panicked"), "{name}: {err}");
        }
    }
}

#[test]
fn an_unwritable_output_is_reported_before_the_run_starts() {
    // The jacksboro drive takes seconds; the refusal must come at once, with no CSV.
    let start = std::time::Instant::now();
    let out = rollcage(&["run", "coast_down", "--out", "/nonexistent-dir/t.csv"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write the telemetry"));
    assert!(start.elapsed().as_secs_f64() < 5.0);
    let out = rollcage(&["run", "coast_down", "--plot", "plot.jpg"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!Path::new("plot.jpg").exists());
}

#[test]
fn view_writes_the_scenario_terrain_and_cars_for_the_viewer() {
    // A plane (15 degrees, sampled on a grid) and a heightfield with primitives.
    for (file, cars) in [
        ("scenarios/parking_slope.toml", 2),
        ("scenarios/demo.toml", 0),
    ] {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let path = root.join(file);
        let out_file = tmp(&format!("view-{cars}.json"));
        let out = rollcage(&[
            "view",
            path.to_str().unwrap(),
            "--out",
            out_file.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("?scenario=view-"));
        let doc: Value =
            serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
        assert_eq!(doc["format"], "rollcage-viewer-scenario");
        let p = rollcage_scenario::load_file(&path).unwrap();
        let t = &doc["terrain"];
        let (nx, ny) = (
            t["nx"].as_u64().unwrap() as usize,
            t["ny"].as_u64().unwrap() as usize,
        );
        assert_eq!(doc["version"], 2);
        let heights: Vec<f64> = from_base64(t["heights"].as_str().unwrap())
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let origin: [f64; 2] = serde_json::from_value(t["origin"].clone()).unwrap();
        let cell = t["cell_size"].as_f64().unwrap();
        assert_eq!(heights.len(), nx * ny);
        let surfaces = from_base64(t["surfaces"].as_str().unwrap());
        assert_eq!(surfaces.len(), nx * ny);
        let palette = t["palette"].as_array().unwrap().len();
        assert!(surfaces.iter().all(|&s| (s as usize) < palette));
        // Every vertex carries the scenario's own ground height there (exactly: the
        // same evaluation the scenario's terrain makes, without primitives).
        for (k, &h) in heights.iter().enumerate().step_by(97) {
            let (x, y) = (
                origin[0] + (k % nx) as f64 * cell,
                origin[1] + (k / nx) as f64 * cell,
            );
            let want = match p.terrain.ground() {
                rollcage::terrain::Ground::Plane(pl) => pl.height_at(x, y).unwrap(),
                rollcage::terrain::Ground::Heightfield(hf) => hf.heights()[k],
                rollcage::terrain::Ground::None | rollcage::terrain::Ground::Mesh(_) => {
                    unreachable!("scenario files have no such ground")
                }
            };
            assert_eq!(h, want, "{file}: vertex {k}");
        }
        assert_eq!(
            t["primitives"].as_array().unwrap().len(),
            p.terrain.primitives().len()
        );
        let vs = doc["vehicles"].as_array().unwrap();
        assert_eq!(vs.len(), p.vehicles.len());
        if cars > 0 {
            assert_eq!(vs.len(), cars);
        }
        for (v, pv) in vs.iter().zip(&p.vehicles) {
            let f: Vec<f64> = serde_json::from_value(v["params_f64"].clone()).unwrap();
            assert_eq!(
                (f.len(), f[0]),
                (rollcage_ffi::RC_PARAMS_DOUBLES, pv.params.mass),
                "RcParams image starts with the mass"
            );
            let start: [f64; 4] = serde_json::from_value(v["start"].clone()).unwrap();
            assert_eq!(start, pv.start);
        }
    }
}

#[test]
fn the_committed_schema_matches_the_scenario_types() {
    let committed = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/schema.json"),
    )
    .unwrap();
    assert_eq!(
        committed,
        rollcage_scenario::json_schema(),
        "scenarios/schema.json is stale: run `rollcage schema > scenarios/schema.json`"
    );
}

#[test]
fn every_telemetry_column_is_documented_with_its_unit() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenarios.md"),
    )
    .unwrap();
    for (name, unit, _) in rollcage_scenario::run::COLUMNS {
        assert!(
            doc.contains(&format!("| `{name}` | {unit} |")),
            "docs/scenarios.md lacks column {name} ({unit})"
        );
    }
}

#[test]
fn the_example_file_of_docs_scenarios_md_checks_and_runs() {
    // The annotated TOML at the top of docs/scenarios.md, as a user would copy it.
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenarios.md"),
    )
    .unwrap();
    let start = doc
        .find("```toml\n")
        .expect("docs/scenarios.md has a TOML example")
        + 8;
    let len = doc[start..].find("```").expect("the example ends");
    let file = tmp("docs_example.toml");
    std::fs::write(&file, &doc[start..start + len]).unwrap();
    let file = file.to_str().unwrap();
    let out = rollcage(&["check", file]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = rollcage(&["run", file, "--quiet", "--json", "-"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    let ice = &v.as_array().unwrap()[0];
    assert_eq!(ice["name"], "ice");
    // Braking from 20 m/s on its ice patch (Kf 0.1): it stops, far beyond asphalt's 23 m.
    assert!(f(ice, "stopping_distance_m") > 100.0, "{ice}");
}

const SHORT_BRAKE: &str = "name = \"short\"\nduration = 1.5\n[terrain.ground.flat]\n[[vehicles]]\npreset = \"buggy\"\n[vehicles.driver.braking]\nspeed = 12.0\nat = 0.5\n";

#[test]
fn a_recorded_run_replays_bit_for_bit_with_the_same_telemetry() {
    let scenario = tmp("short_brake.toml");
    std::fs::write(&scenario, SHORT_BRAKE).unwrap();
    let (rec, csv_run, csv_replay) = (tmp("run.replay"), tmp("run.csv"), tmp("replay.csv"));
    let out = rollcage(&[
        "run",
        scenario.to_str().unwrap(),
        "-q",
        "--record",
        rec.to_str().unwrap(),
        "--out",
        csv_run.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = rollcage(&[
        "replay",
        rec.to_str().unwrap(),
        "--out",
        csv_replay.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("bit-identical"), "{stdout}");
    assert_eq!(
        std::fs::read(&csv_run).unwrap(),
        std::fs::read(&csv_replay).unwrap(),
        "the replay's telemetry is the run's"
    );
}

#[test]
fn a_corrupt_cut_foreign_or_missing_replay_exits_2_with_a_message() {
    let scenario = tmp("short_brake2.toml");
    std::fs::write(&scenario, SHORT_BRAKE).unwrap();
    let rec = tmp("good.replay");
    let out = rollcage(&[
        "run",
        scenario.to_str().unwrap(),
        "-q",
        "--record",
        rec.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let good = std::fs::read(&rec).unwrap();
    let mut flipped = good.clone();
    flipped[good.len() / 2] ^= 0x20;
    let mut newer = good.clone();
    newer[8] = 9;
    let cases: [(&str, Vec<u8>, &str); 5] = [
        ("flipped.replay", flipped, "corrupt: checksum"),
        ("cut.replay", good[..good.len() - 100].to_vec(), "truncated"),
        ("newer.replay", newer, "version 9 is not supported"),
        (
            "foreign.replay",
            SHORT_BRAKE.as_bytes().to_vec(),
            "not a rollcage replay",
        ),
        ("empty.replay", Vec::new(), "not a rollcage replay"),
    ];
    for (name, bytes, says) in cases {
        let path = tmp(name);
        std::fs::write(&path, bytes).unwrap();
        let out = rollcage(&["replay", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(says), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let out = rollcage(&["replay", tmp("no-such.replay").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}

#[test]
fn a_replay_that_diverges_exits_1_naming_the_vehicle() {
    let scenario = tmp("short_brake3.toml");
    std::fs::write(&scenario, SHORT_BRAKE).unwrap();
    let rec = tmp("diverge.replay");
    let out = rollcage(&[
        "run",
        scenario.to_str().unwrap(),
        "-q",
        "--record",
        rec.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    // An edit behind a valid checksum: what a different build computing other bits
    // would look like from the outside.
    let mut r =
        rollcage_scenario::replay::Replay::from_bytes(&std::fs::read(&rec).unwrap()).unwrap();
    r.vehicles[0].final_hash ^= 1;
    std::fs::write(&rec, r.to_bytes()).unwrap();
    let out = rollcage(&["replay", rec.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("diverged") && err.contains("vehicle car0"),
        "{err}"
    );
}

#[test]
fn check_and_run_warn_when_the_step_is_too_long_for_the_springs() {
    let stiff = "name = \"stiff\"\nduration = 0.5\ndt = 0.03333\nrecord_hz = 10.0\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.set]\nsuspension_frequency_hz = 8.0\n[vehicles.driver.coast_down]\n";
    let out = check_file("stiff.toml", stiff);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: vehicle car0: suspension too stiff for this step"),
        "{err}"
    );
    let out = rollcage(&["run", tmp("stiff.toml").to_str().unwrap(), "-q"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("suspension too stiff"));
    // The default step and springs say nothing.
    let out = check_file("calm.toml", GOOD);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn the_bridge_from_an_obj_file_is_driven_over_and_under() {
    let csv = tmp("bridge.csv");
    let out = rollcage(&["run", "bridge", "-q", "--out", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (v, x, y, z) = (col("vehicle"), col("x_m"), col("y_m"), col("z_m"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let num = |r: &[&str], k: usize| r[k].parse::<f64>().unwrap();
    // The ride height on flat ground is the first row's (at rest on z = 0).
    let ride = num(&rows[0], z);
    let on = |name: &'static str| rows.iter().filter(move |r| r[v] == name);
    // The deck (x in [45, 65], top 4.2 m; the OBJ is y up, so this also checks the
    // axis change): the car on it rides 4.2 m above its ride height on the ground,
    // within 5 cm of bounce from the ramp's crest.
    let deck: Vec<f64> = on("over")
        .filter(|r| (48.0..62.0).contains(&num(r, x)))
        .map(|r| num(r, z))
        .collect();
    assert!(deck.len() > 10, "the car crossed the deck");
    assert!(
        deck.iter().all(|&h| (h - (4.2 + ride)).abs() < 0.05),
        "deck heights {deck:?}"
    );
    // Under the deck the other car stays on the ground (the deck's underside is 3.8 m
    // up): within a millimetre of its ride height all the way.
    let under: Vec<(f64, f64)> = on("under").map(|r| (num(r, y), num(r, z))).collect();
    assert!(under.iter().any(|p| p.0.abs() < 1.0), "it passed under");
    assert!(
        under.iter().all(|p| (p.1 - ride).abs() < 1e-3),
        "under the deck: {under:?}"
    );
}

#[test]
fn a_bad_mesh_file_is_named_in_one_located_message() {
    let dir = tmp("meshes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let scenario = |file: &str| {
        format!(
            "name = \"m\"\nduration = 1.0\n[terrain.ground.mesh]\nfile = \"{file}\"\n[[vehicles]]\n[vehicles.driver.coast_down]\n"
        )
    };
    for (file, says) in [
        ("broken.obj", "line 3: face corner 7 names no vertex"),
        ("missing.obj", "cannot read"),
    ] {
        let path = dir.join("m.toml");
        std::fs::write(&path, scenario(file)).unwrap();
        let out = rollcage(&["check", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("terrain.ground.mesh.file") && err.contains(says),
            "{err}"
        );
    }
}

#[test]
fn a_reader_that_closes_the_pipe_early_ends_the_command_quietly_not_with_a_panic() {
    use std::process::Stdio;
    // `rollcage ... | head -1`: the reader closes stdout before the command writes. The
    // run and the table have work to do before their first line, so the pipe is closed
    // by then; `list` and `schema` may write first into the pipe's buffer, which passes
    // either way.
    for args in [
        &["run", "coast_down", "--quiet", "--json", "-"][..],
        &["run", "coast_down", "--quiet"][..],
        &["list"][..],
        &["schema"][..],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rollcage"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("it ends");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: nothing on stderr, got {err}");
    }
}

/// A scenario whose telemetry cannot fit in memory (64 cars for an hour at 240 Hz: 55
/// million rows of 784 B, 41 GiB) is refused by `check` and `run` with exit 2 and a
/// message saying what to lower, before any step; it used to pass `check` and then abort
/// in `run` on a failed allocation ("memory allocation of ... bytes failed", status 134).
/// A recorded run whose replay would not fit (one car, 1e8 steps of 1e-5 s: 6.8 GiB of
/// controls) is refused the same way, while the same run unrecorded is fine.
#[test]
fn a_run_whose_telemetry_or_replay_cannot_fit_in_memory_is_refused_up_front() {
    let mut text = "name = \"huge\"\nduration = 3600.0\nrecord_hz = 240.0\n[terrain.ground.flat]\n"
        .to_string();
    for i in 0..64 {
        text += &format!(
            "[[vehicles]]\nstart = {{ x = {}.0 }}\n[vehicles.driver.parked]\n",
            10 * i
        );
    }
    let path = tmp("huge_telemetry.toml");
    std::fs::write(&path, &text).unwrap();
    for cmd in ["check", "run"] {
        let started = std::time::Instant::now();
        let mut args = vec![cmd, path.to_str().unwrap()];
        if cmd == "run" {
            args.push("-q");
        }
        let out = rollcage(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains("record_hz") && err.contains("GiB") && !err.contains("panicked"),
            "{cmd}: {err}"
        );
        assert!(
            started.elapsed().as_secs_f64() < 20.0,
            "{cmd} ran instead of refusing"
        );
    }
    let long = "name = \"long\"\nduration = 1000.0\ndt = 0.00001\nrecord_hz = 0.01\n\
                [terrain.ground.flat]\n[[vehicles]]\n[vehicles.driver.parked]\n";
    let path = tmp("huge_replay.toml");
    std::fs::write(&path, long).unwrap();
    let replay = tmp("huge.replay");
    let out = rollcage(&[
        "run",
        path.to_str().unwrap(),
        "-q",
        "--record",
        replay.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("replay") && err.contains("GiB"), "{err}");
    let out = check_file("huge_replay_check.toml", long);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A mistyped built-in name (`demoo`) is neither a file nor a built-in: every command
/// that takes FILE says both, with the built-in names, and exits 2 (it used to report
/// only "cannot read the file: No such file or directory").
#[test]
fn a_mistyped_built_in_name_is_answered_with_the_built_in_names() {
    for cmd in ["run", "check", "view"] {
        let out = rollcage(&[cmd, "demoo"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains("no built-in scenario") && err.contains("demo, rollover"),
            "{cmd}: {err}"
        );
    }
}

/// `rollcage view FILE --out` somewhere the viewer's server does not serve (it serves
/// only viewer/dist) says so, instead of only printing an address whose `?scenario=`
/// the page cannot fetch; written into viewer/dist it prints no such warning.
#[test]
fn view_into_a_folder_the_viewer_does_not_serve_says_where_it_must_go() {
    let elsewhere = tmp("view-elsewhere.json");
    let out = rollcage(&["view", "demo", "--out", elsewhere.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("serves only") && text.contains("viewer"),
        "{text}"
    );
    let dist = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../viewer/dist");
    std::fs::create_dir_all(&dist).unwrap();
    let served = dist.join(format!("cli-test-{}.json", std::process::id()));
    let out = rollcage(&["view", "demo", "--out", served.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    let _ = std::fs::remove_file(&served);
    assert!(
        out.status.success() && !text.contains("serves only"),
        "{text}"
    );
}

/// The address `view` prints is on the port the page is served on (`make view PORT=N`
/// passes `--port`); it always said 8080.
#[test]
fn view_prints_the_address_on_the_port_it_is_given() {
    let out_file = tmp("view-port.json");
    for (args, address, make) in [
        (
            vec![],
            "http://127.0.0.1:8080/?scenario=view-port.json",
            "`make run`",
        ),
        (
            vec!["--port", "18601"],
            "http://127.0.0.1:18601/?scenario=view-port.json",
            "`make run PORT=18601`",
        ),
    ] {
        let mut all = vec!["view", "demo", "--out", out_file.to_str().unwrap()];
        all.extend(args);
        let out = rollcage(&all);
        let text = String::from_utf8_lossy(&out.stdout);
        // The address, and the make command that serves on that port.
        let shown = text.contains(address) && text.contains(make);
        assert!(out.status.success() && shown, "{text}");
    }
    let out = rollcage(&[
        "view",
        "demo",
        "--out",
        out_file.to_str().unwrap(),
        "--port",
        "70000",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "a port above 65535 is bad input"
    );
}

/// On a terminal `replay` shows the progress bar `run` shows (it showed none, however
/// long the replay), and `-q` turns it off. Runs the binary under `script`, which gives
/// it a pseudo-terminal; `ROLLCAGE_PROGRESS_DELAY_S=0` shows the bar at once rather than
/// after the first second. Skipped where `script` (util-linux) is missing.
#[test]
fn replay_shows_a_progress_bar_on_a_terminal_as_run_does() {
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("no `script` command: the terminal progress check is skipped");
        return;
    }
    let replay = tmp("progress.replay");
    let replay = replay.to_str().unwrap();
    let rec = rollcage(&["run", "coast_down", "-q", "--record", replay]);
    assert!(
        rec.status.success(),
        "{}",
        String::from_utf8_lossy(&rec.stderr)
    );
    let bin = env!("CARGO_BIN_EXE_rollcage");
    for (args, bar) in [
        ("run coast_down".to_string(), true),
        (format!("replay {replay}"), true),
        (format!("replay {replay} -q"), false),
    ] {
        let out = Command::new("script")
            .args(["-qec", &format!("{bin} {args}"), "/dev/null"])
            .env("ROLLCAGE_PROGRESS_DELAY_S", "0")
            .output()
            .expect("script runs");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{args}: {text}");
        assert_eq!(text.contains("% simulated"), bar, "{args}: {text}");
    }
}

/// Every key of the JSON summary (`run --json -`) is named in docs/scenarios.md's
/// "Summary" section (`name` and `duration_s` were not).
#[test]
fn every_summary_key_is_documented() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenarios.md"),
    )
    .unwrap();
    let section = doc
        .split("## Summary")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("docs/scenarios.md has a Summary section");
    let out = rollcage(&["run", "coast_down", "--json", "-"]);
    let all: Vec<Value> = serde_json::from_slice(&out.stdout).expect("JSON summary");
    let keys: Vec<String> = all[0].as_object().unwrap().keys().cloned().collect();
    let missing: Vec<&String> = keys
        .iter()
        .filter(|k| !section.contains(&format!("`{k}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "summary keys not in docs/scenarios.md: {missing:?}"
    );
}

/// A `record_hz` above 1/dt is refused naming 1/dt as written (240 Hz for the default
/// step), not the internal rounding room it was compared with ("<= 240.000000001").
#[test]
fn a_record_rate_above_one_per_step_names_one_over_dt() {
    let out = check_file(
        "fast_record.toml",
        "name = \"x\"\nduration = 1.0\nrecord_hz = 500\n[terrain.ground.flat]\n[[vehicles]]\n[vehicles.driver.coast_down]\n",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("<= 1 / dt = 240 Hz") && !err.contains("240.0000"),
        "{err}"
    );
}

/// An output given the scenario's own path (`--out mine.toml`) is refused with exit 2
/// and the file is left as it was (it used to be replaced by the telemetry CSV), and
/// two outputs on one path (`--out x --json x`) are refused the same way, for `run`,
/// `replay` and `view`.
#[test]
fn an_output_onto_the_input_or_onto_another_output_is_refused() {
    let mine = tmp("mine.toml");
    std::fs::write(&mine, GOOD).unwrap();
    let m = mine.to_str().unwrap();
    let out = rollcage(&["run", m, "-q", "--out", m]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--out") && err.contains("input"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap(),
        GOOD,
        "the scenario was changed"
    );
    let same = tmp("same.out");
    let s = same.to_str().unwrap();
    let out = rollcage(&["run", m, "-q", "--out", s, "--json", s]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--json") && err.contains("--out"), "{err}");
    let rec = tmp("mine.replay");
    let r = rec.to_str().unwrap();
    assert!(rollcage(&["run", m, "-q", "--record", r]).status.success());
    let before = std::fs::read(&rec).unwrap();
    let out = rollcage(&["replay", r, "--out", r]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&rec).unwrap(),
        before,
        "the replay was changed"
    );
    let out = rollcage(&["view", m, "--out", m]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap(),
        GOOD,
        "view changed the scenario"
    );
    // Different paths, and `--json -`, still run.
    let ok = rollcage(&["run", m, "-q", "--out", s, "--json", "-"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
}

/// `rollcage --help` says what FILE is and what the exit codes mean (they were only in
/// docs/cli.md and the source), and every subcommand has a --help that exits 0.
#[test]
fn the_help_names_file_and_the_exit_codes() {
    let out = rollcage(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("Exit codes: 0 success; 1 ") && text.contains("2 bad input"),
        "{text}"
    );
    assert!(text.contains("rollcage list"), "{text}");
    for cmd in ["run", "replay", "list", "check", "view", "schema"] {
        let out = rollcage(&[cmd, "--help"]);
        assert!(
            out.status.success(),
            "{cmd} --help: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Usage: rollcage"),
            "{cmd}"
        );
    }
}
