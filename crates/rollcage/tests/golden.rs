//! Golden hashes of the canonical runs (`scenes::CANONICAL_RUNS`): the full final state,
//! bit for bit. The same values are checked by every face (wasm, Python).
//!
//! A change of golden is a change of physics or of arithmetic order. Each value carries
//! a comment saying why it last changed; update it only with such a comment.

use rollcage::scenes::CANONICAL_RUNS;

/// (run name, golden hash of the final state).
const GOLDEN: [(&str, u64); 5] = [
    // Changed with the implicit gyroscopic term (the explicit one spun tumbling cars up)
    // and the bounded chassis damper; park_on_slope never tumbles or touches the body
    // and kept its value.
    ("hills_weave", 0x747587c88eae64f0),
    ("ramp_jump", 0x3390757dd991c70d),
    ("suv_rollover", 0x45cf1bd78a936a1e),
    ("park_on_slope", 0xfa350414fe105f86),
    ("demo_tour", 0x6621bc46440e620f),
];

#[test]
fn every_canonical_run_reproduces_its_golden_hash() {
    for run in CANONICAL_RUNS {
        let state = run.run();
        assert!(state.is_finite(), "{}: non-finite state", run.name);
        let hash = state.bit_hash();
        let golden = GOLDEN
            .iter()
            .find(|g| g.0 == run.name)
            .expect("golden listed")
            .1;
        if hash != golden {
            panic!(
                "{}: hash 0x{hash:016x} != golden 0x{golden:016x}\nall runs now:\n{}",
                run.name,
                CANONICAL_RUNS
                    .iter()
                    .map(|r| format!("    (\"{}\", 0x{:016x}),", r.name, r.run().bit_hash()))
                    .collect::<Vec<_>>()
                    .join("\n")
            );
        }
    }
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
