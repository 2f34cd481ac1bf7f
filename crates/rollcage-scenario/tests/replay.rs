//! Replay files: a recorded run replays to bit-identical final states; a file that was
//! cut, changed, written by a newer version or is not a replay at all is refused with a
//! message; a control log edited behind a valid checksum replays to a reported mismatch.

use rollcage::snapshot::{self, Reader};
use rollcage_scenario::replay::{self, Replay, REPLAY_MAGIC, REPLAY_VERSION};
use rollcage_scenario::{builtin, run};

fn builtin_text(name: &str) -> &'static str {
    builtin::BUILTIN
        .iter()
        .find(|b| b.0 == name)
        .unwrap_or_else(|| panic!("built-in {name}"))
        .1
}

fn recorded(text: &str) -> (run::RunResult, Replay) {
    let p = rollcage_scenario::load_str(text, "test.toml", Some(std::path::Path::new("scenarios")))
        .expect("scenario loads");
    run::run_recorded(&p, &mut |_, _| {}).expect("runs")
}

const SHORT: &str = r#"
name = "short"
duration = 1.0
[terrain.ground.flat]
[[vehicles]]
preset = "sedan"
[vehicles.driver.braking]
speed = 10.0
at = 0.5
"#;

#[test]
fn a_recorded_closed_loop_run_replays_to_the_same_bits() {
    // The fishhook's driver reads the state every step: the log must carry its output.
    let (result, rec) = recorded(builtin_text("fishhook"));
    let bytes = rec.to_bytes();
    let back = Replay::from_bytes(&bytes).expect("reads back");
    assert_eq!(back, rec);
    let played = replay::play(&back, &mut |_, _| {}).unwrap();
    assert!(played.mismatches().is_empty(), "{:?}", played.hashes);
    // Every car replayed, so the comparison below is not over an empty zip.
    assert!(!result.vehicles.is_empty());
    assert_eq!(played.result.vehicles.len(), result.vehicles.len());
    for (a, b) in played.result.vehicles.iter().zip(&result.vehicles) {
        assert!(!b.samples.is_empty());
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!(x.state.bit_hash(), y.state.bit_hash());
            assert_eq!(x.controls, y.controls);
        }
        assert_eq!(a.summary, b.summary);
    }
}

#[test]
fn a_replay_needs_no_scenario_file_or_heightmap() {
    // The Jacksboro drive reads a DEM from scenarios/terrain: the replay carries it.
    let p = rollcage_scenario::load_file(&builtin::path("jacksboro_drive").unwrap()).unwrap();
    let mut short = p.clone();
    short.steps = 240;
    let (_, rec) = run::run_recorded(&short, &mut |_, _| {}).unwrap();
    let played = replay::play(
        &Replay::from_bytes(&rec.to_bytes()).unwrap(),
        &mut |_, _| {},
    )
    .unwrap();
    assert!(played.mismatches().is_empty());
    assert_eq!(rec.terrain, p.terrain);
}

#[test]
fn every_one_byte_change_and_every_cut_of_a_replay_is_refused() {
    let (_, rec) = recorded(SHORT);
    let bytes = rec.to_bytes();
    for i in 0..bytes.len() {
        let mut bad = bytes.clone();
        bad[i] ^= 0x04;
        assert!(
            Replay::from_bytes(&bad).is_err(),
            "byte {i} changed, accepted"
        );
        assert!(
            Replay::from_bytes(&bytes[..i]).is_err(),
            "cut at {i}, accepted"
        );
    }
}

#[test]
fn a_newer_version_is_refused_with_both_numbers() {
    let (_, rec) = recorded(SHORT);
    let mut bytes = rec.to_bytes();
    bytes[8..12].copy_from_slice(&(REPLAY_VERSION + 1).to_le_bytes());
    let e = Replay::from_bytes(&bytes).unwrap_err().to_string();
    assert!(
        e.contains(&format!("version {}", REPLAY_VERSION + 1))
            && e.contains(&format!("reads versions up to {REPLAY_VERSION}")),
        "{e}"
    );
    let e = Replay::from_bytes(b"name = \"a scenario, not a replay\"").unwrap_err();
    assert!(e.to_string().contains("not a rollcage replay"), "{e}");
}

#[test]
fn an_edited_control_log_behind_a_valid_checksum_replays_to_a_mismatch() {
    let (_, rec) = recorded(SHORT);
    let mut edited = rec.clone();
    // One control of one step, a little.
    edited.vehicles[0].controls[100].steer += 0.01;
    let bytes = edited.to_bytes();
    assert_eq!(&bytes[..8], &REPLAY_MAGIC);
    let played = replay::play(&Replay::from_bytes(&bytes).unwrap(), &mut |_, _| {}).unwrap();
    let m = played.mismatches();
    assert_eq!(m.len(), 1, "the edit shows in the final state");
    assert_eq!(m[0].recorded, rec.vehicles[0].final_hash);
}

#[test]
fn a_log_shorter_than_the_steps_is_refused() {
    let (_, mut rec) = recorded(SHORT);
    rec.vehicles[0].controls.pop();
    let e = Replay::from_bytes(&rec.to_bytes()).unwrap_err().to_string();
    assert!(e.contains("controls for"), "{e}");
}

#[test]
fn a_replay_and_a_vehicle_snapshot_are_refused_by_name_as_each_other() {
    // The core names the replay's magic for its errors; it must be this crate's.
    assert!(rollcage::snapshot::KNOWN_MAGICS
        .iter()
        .any(|(m, name)| **m == REPLAY_MAGIC && *name == "rollcage replay"));
    let (_, rec) = recorded(SHORT);
    let err = rollcage::Vehicle::from_bytes(&rec.to_bytes()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "this is a rollcage replay, not a rollcage vehicle snapshot"
    );
    let car = rollcage::Vehicle::new(rollcage::VehicleParams::sedan()).unwrap();
    let e = Replay::from_bytes(&car.to_bytes()).unwrap_err();
    assert!(
        e.to_string()
            .contains("rollcage vehicle snapshot, not a rollcage replay"),
        "{e}"
    );
}

/// Car "a" at 6 m/s from x = 0 towards car "b", standing free 15 m ahead, for 4 s.
fn convoy(vehicle_contact: bool) -> String {
    format!(
        r#"
name = "convoy"
duration = 4.0
vehicle_contact = {vehicle_contact}
[terrain.ground.flat]
[[vehicles]]
name = "a"
[vehicles.driver.constant_speed]
speed = 6.0
[[vehicles]]
name = "b"
[vehicles.start]
x = 15.0
speed = 0.0
[vehicles.driver.coast_down]
"#
    )
}

#[test]
fn cars_of_a_scenario_with_vehicle_contact_collide_and_replay_to_the_same_bits() {
    let last_x =
        |r: &run::RunResult, i: usize| r.vehicles[i].samples.last().unwrap().state.position_w.x;
    // Off: car a drives through car b, which never moves.
    let (through, rec_off) = recorded(&convoy(false));
    assert!(
        last_x(&through, 0) > last_x(&through, 1),
        "a did not pass b"
    );
    assert!((last_x(&through, 1) - 15.0).abs() < 0.01);
    assert!(
        !Replay::from_bytes(&rec_off.to_bytes())
            .unwrap()
            .vehicle_contact
    );
    // On: car a meets car b after about (15 - 4.885) / 6 = 1.7 s and pushes it on; a
    // stays behind b by the boxes' length (4.885 m, less 0.15 m of spring give).
    let (result, rec) = recorded(&convoy(true));
    let (xa, xb) = (last_x(&result, 0), last_x(&result, 1));
    assert!(xb > 15.5, "b was not pushed: {xb}");
    assert!(xb - xa > 4.885 - 0.15, "a at {xa}, b at {xb}");
    // The replay says so, and steps the two together again to the same bits.
    let bytes = rec.to_bytes();
    assert_eq!(bytes[8..12], REPLAY_VERSION.to_le_bytes());
    let back = Replay::from_bytes(&bytes).unwrap();
    assert!(back.vehicle_contact);
    assert_eq!(back, rec);
    let played = replay::play(&back, &mut |_, _| {}).unwrap();
    assert!(played.mismatches().is_empty(), "{:?}", played.hashes);
    assert_eq!(
        (played.result.vehicles.len(), result.vehicles.len()),
        (2, 2)
    );
    for (a, b) in played.result.vehicles.iter().zip(&result.vehicles) {
        assert_eq!(a.summary, b.summary);
    }
}

/// `rec`'s file as replay version 1 (no vehicle-contact flag) or 2 (the flag only when
/// contact is on) wrote it: the parameters of each vehicle without the anti-roll bars'
/// 16 bytes at their end.
fn as_older_version(rec: &Replay, version: u32) -> Vec<u8> {
    let bytes = rec.to_bytes();
    let body = snapshot::unframe(&bytes, &REPLAY_MAGIC, REPLAY_VERSION, "x").unwrap();
    let mut r = Reader::new(body);
    let at = |r: &Reader| body.len() - r.remaining();
    r.str().unwrap();
    r.f64().unwrap();
    r.u64().unwrap();
    r.u64().unwrap();
    let flag_at = at(&r);
    assert!(r.u32().unwrap() == u32::from(rec.vehicle_contact));
    let mut old = body[..flag_at].to_vec();
    if version == 2 && rec.vehicle_contact {
        old.extend_from_slice(&1u32.to_le_bytes());
    }
    let mut from = at(&r);
    r.bytes().unwrap();
    let n = r.count(1).unwrap();
    for _ in 0..n {
        r.str().unwrap();
        let params_at = at(&r);
        snapshot::read_params(&mut r).unwrap();
        old.extend_from_slice(&body[from..at(&r) - 16]);
        from = at(&r);
        snapshot::read_state(&mut r).unwrap();
        r.u64().unwrap();
        let count = r.count(snapshot::CONTROLS_BYTES).unwrap();
        for _ in 0..count {
            snapshot::read_controls(&mut r).unwrap();
        }
        assert!(at(&r) > params_at);
    }
    old.extend_from_slice(&body[from..]);
    snapshot::frame(&REPLAY_MAGIC, version, &old)
}

#[test]
fn replays_written_before_the_anti_roll_bars_still_read_and_replay_to_the_same_bits() {
    // Version 1 was written for runs without vehicle contact, version 2 for runs with.
    for (contact, version) in [(false, 1), (true, 2)] {
        let (_, rec) = recorded(&convoy(contact));
        {
            let old = Replay::from_bytes(&as_older_version(&rec, version))
                .unwrap_or_else(|e| panic!("contact {contact}, version {version}: {e}"));
            assert_eq!(old, rec, "contact {contact}, version {version}");
            let played = replay::play(&old, &mut |_, _| {}).unwrap();
            assert!(played.mismatches().is_empty(), "{:?}", played.hashes);
        }
    }
}
