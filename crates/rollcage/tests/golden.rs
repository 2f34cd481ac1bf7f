//! Golden hashes of the canonical runs (`scenes::CANONICAL_RUNS`): the full final state,
//! bit for bit. The values live in `golden.json` beside this file, the one source that
//! every face checks: this test (run by `make test` under the dev profile, the
//! `golden-debug` profile with the core at opt-level 0, and `--release`), the wasm build
//! under Node (`viewer/test/golden.ts`) and the Python package.
//!
//! A change of golden is a change of physics or of arithmetic order. Each value carries
//! a `why` saying why it last changed; update it only with such a reason.

use rollcage::scenes::CANONICAL_RUNS;

/// (run name, golden hash) from `golden.json`.
fn golden() -> Vec<(String, u64)> {
    let doc: serde_json::Value =
        serde_json::from_str(include_str!("golden.json")).expect("golden.json parses");
    doc["runs"]
        .as_array()
        .expect("golden.json has runs")
        .iter()
        .map(|r| {
            let name = r["name"].as_str().expect("name").to_string();
            let hex = r["hash"].as_str().expect("hash");
            let hash = u64::from_str_radix(hex.trim_start_matches("0x"), 16).expect("hex hash");
            assert!(
                r["why"].as_str().is_some_and(|w| !w.is_empty()),
                "{name}: every golden says why it last changed"
            );
            (name, hash)
        })
        .collect()
}

#[test]
fn golden_json_lists_every_canonical_run_in_order() {
    let names: Vec<String> = golden().into_iter().map(|g| g.0).collect();
    let runs: Vec<&str> = CANONICAL_RUNS.iter().map(|r| r.name).collect();
    assert_eq!(names, runs);
}

#[test]
fn every_canonical_run_reproduces_its_golden_hash() {
    let golden = golden();
    let mut wrong = Vec::new();
    let mut now = Vec::new();
    for run in CANONICAL_RUNS {
        let state = run.run();
        assert!(state.is_finite(), "{}: non-finite state", run.name);
        let hash = state.bit_hash();
        let want = golden
            .iter()
            .find(|g| g.0 == run.name)
            .expect("golden listed")
            .1;
        if hash != want {
            wrong.push(format!(
                "{}: hash 0x{hash:016x} != golden 0x{want:016x}",
                run.name
            ));
        }
        now.push(format!("{}: \"0x{hash:016x}\"", run.name));
    }
    assert!(
        wrong.is_empty(),
        "{}\nall runs now (paste into golden.json with a `why`):\n{}",
        wrong.join("\n"),
        now.join("\n")
    );
}

#[test]
fn the_same_run_twice_gives_the_same_bits() {
    for run in CANONICAL_RUNS {
        assert_eq!(run.run().bit_hash(), run.run().bit_hash(), "{}", run.name);
    }
}

#[test]
fn a_one_ulp_change_of_the_start_changes_the_hash() {
    // The hash must see every bit: nudge the start by one ulp and it must differ.
    let run = CANONICAL_RUNS[0];
    let terrain = rollcage::scenes::by_name(run.scene).unwrap();
    let (model, mut state) = run.start(&terrain);
    let mut nudged = state;
    nudged.position_w.x = f64::from_bits(nudged.position_w.x.to_bits() + 1);
    assert_ne!(state.bit_hash(), nudged.bit_hash());
    let c = (run.controls)(0);
    model.step(&terrain, &mut state, &c, run.dt).unwrap();
    model.step(&terrain, &mut nudged, &c, run.dt).unwrap();
    assert_ne!(state.bit_hash(), nudged.bit_hash());
}

#[test]
fn each_canonical_run_shows_what_it_is_named_for() {
    let by = |name: &str| {
        CANONICAL_RUNS
            .iter()
            .find(|r| r.name == name)
            .unwrap()
            .run()
    };
    // Driving the hills: still upright and moving after 10 s.
    let s = by("hills_weave");
    assert!(s.speed() > 10.0 && s.tilt() < 0.3);
    // The rollover run ends on the side or roof, at rest.
    let s = by("suv_rollover");
    assert!(s.tilt() > 1.2 && s.speed() < 0.05);
    // Parked on the 15 degree slope: at rest, tilted with the slope (0.26 rad).
    let s = by("park_on_slope");
    assert!(s.speed() < 1e-3 && (s.tilt() - 15f64.to_radians()).abs() < 0.02);
    // The jump lands and drives on upright.
    let s = by("ramp_jump");
    assert!(s.speed() > 10.0 && s.tilt() < 0.1 && !s.airborne());
}
