//! Snapshot and restore: a batch saved half way and restored into a fresh batch ends
//! bit for bit where the uninterrupted run ends, in memory and through bytes; bytes that
//! were cut, changed, written by a newer version or taken on another terrain are refused
//! with an error, never a panic.

use std::sync::Arc;

use rollcage::batch::{BATCH_SNAPSHOT_MAGIC, BATCH_SNAPSHOT_VERSION};
use rollcage::snapshot::{self, SnapshotError};
use rollcage::{
    scenes, Batch, BatchSnapshot, Controls, FixedStepClock, GroundPlaneReading, ModelReadings,
    Terrain, Vehicle, VehicleModel, VehicleParams, VehicleSnapshot, VehicleState,
    VEHICLE_SNAPSHOT_MAGIC, VEHICLE_SNAPSHOT_VERSION,
};

const DT: f64 = 1.0 / 240.0;

/// A batch on the demo scene with two models, eight cars doing different things, and
/// two removals, so the id table has reused and free slots.
fn busy_batch() -> Batch {
    let mut b = Batch::new(Arc::new(scenes::demo()));
    let sedan = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let buggy = b
        .add_model(VehicleModel::new(VehicleParams::buggy()).unwrap())
        .unwrap();
    let mut ids = Vec::new();
    for i in 0..10 {
        let m = if i % 3 == 0 { buggy } else { sedan };
        ids.push(
            b.add_on_ground(m, -40.0 + 9.0 * i as f64, -10.0, 0.1 * i as f64, 0.0)
                .unwrap(),
        );
    }
    b.remove(ids[2]).unwrap();
    b.remove(ids[7]).unwrap();
    let again = b.add_on_ground(sedan, 0.0, 30.0, 1.0, 0.5).unwrap();
    ids.push(again);
    for (k, &id) in ids.iter().enumerate() {
        if b.contains(id) {
            let c = Controls {
                throttle: 0.3 + 0.07 * k as f64,
                steer: 0.4 * ((k as f64) - 5.0) / 5.0,
                handbrake: if k == 4 { 1.0 } else { 0.0 },
                reverse: k == 9,
                ..Controls::default()
            };
            b.set_controls(id, c).unwrap();
        }
    }
    b
}

fn hashes(b: &Batch) -> Vec<(rollcage::VehicleId, u64)> {
    b.ids()
        .iter()
        .zip(b.states())
        .map(|(&id, s)| (id, s.bit_hash()))
        .collect()
}

#[test]
fn a_thousand_steps_equal_five_hundred_a_restore_into_a_fresh_batch_and_five_hundred() {
    let mut straight = busy_batch();
    straight.step(DT, 1000).unwrap();

    let mut first = busy_batch();
    first.step(DT, 500).unwrap();
    let snap = first.snapshot();
    drop(first);
    let mut second = Batch::from_snapshot(Arc::new(scenes::demo()), &snap).unwrap();
    second.step(DT, 500).unwrap();

    assert_eq!(hashes(&second), hashes(&straight));
    // The cars did move in the second half (the test is not comparing two rests).
    assert!(straight
        .states()
        .zip(snap.states())
        .all(|(a, b)| a.bit_hash() != b.bit_hash()));
}

#[test]
fn a_restore_through_bytes_is_as_exact_as_one_in_memory() {
    let mut straight = busy_batch();
    straight.step(DT, 1000).unwrap();

    let mut first = busy_batch();
    first.step(DT, 500).unwrap();
    let bytes = first.snapshot().to_bytes();
    let snap = BatchSnapshot::from_bytes(&bytes).unwrap();
    assert_eq!(snap, first.snapshot(), "bytes round trip");
    let mut second = Batch::from_snapshot(Arc::new(scenes::demo()), &snap).unwrap();
    second.set_threads(2).unwrap();
    second.step(DT, 500).unwrap();
    assert_eq!(hashes(&second), hashes(&straight));
}

#[test]
fn ids_issued_before_a_snapshot_keep_their_meaning_after_a_restore() {
    let mut b = busy_batch();
    let ids = b.ids().to_vec();
    let snap = b.snapshot();
    let model = b.model_of(ids[0]).unwrap();
    let removed = ids[3];
    b.remove(removed).unwrap();
    let newcomer = b.add_on_ground(model, 0.0, 0.0, 0.0, 0.0).unwrap();
    b.restore(&snap).unwrap();
    assert!(b.contains(removed), "restored vehicle is back under its id");
    assert_eq!(b.ids(), &ids[..]);
    // The newcomer took the removed vehicle's slot at a new generation: after the
    // restore the slot holds that vehicle again at its old one, so the newcomer's id
    // is stale.
    assert!(!b.contains(newcomer));
    // And the next vehicle added gets the same id as it would have before.
    let mut c = Batch::from_snapshot(b.terrain().clone(), &snap).unwrap();
    assert_eq!(
        b.add_on_ground(model, 1.0, 1.0, 0.0, 0.0).unwrap(),
        c.add_on_ground(model, 1.0, 1.0, 0.0, 0.0).unwrap()
    );
}

#[test]
fn a_snapshot_from_another_terrain_is_refused_and_changes_nothing() {
    let mut b = busy_batch();
    let snap = b.snapshot();
    let err = Batch::from_snapshot(Arc::new(scenes::hills(64, 100.0, 1.0)), &snap).unwrap_err();
    assert!(
        matches!(err, SnapshotError::TerrainMismatch { .. }),
        "{err}"
    );
    b.step(DT, 10).unwrap();
    let before = hashes(&b);
    let mut other = Batch::new(Arc::new(rollcage::Terrain::flat()));
    assert!(other.restore(&snap).is_err());
    assert!(other.is_empty());
    assert_eq!(hashes(&b), before);
}

fn small_snapshot_bytes() -> Vec<u8> {
    let mut b = Batch::new(Arc::new(rollcage::Terrain::flat()));
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let id = b.add_on_ground(m, 0.0, 0.0, 0.0, 0.0).unwrap();
    b.set_controls(id, Controls::throttle(0.5)).unwrap();
    b.step(DT, 30).unwrap();
    b.snapshot().to_bytes()
}

#[test]
fn every_one_byte_change_of_a_snapshot_is_refused() {
    // The lowest and the highest bit of every byte.
    every_byte_changed_is_refused(&small_snapshot_bytes(), &[0x01, 0x80], |b| {
        BatchSnapshot::from_bytes(b).map(|_| ())
    });
}

/// `bytes` reads, and every byte of it XORed with each of `flips` does not.
fn every_byte_changed_is_refused(
    bytes: &[u8],
    flips: &[u8],
    read: impl Fn(&[u8]) -> Result<(), SnapshotError>,
) {
    assert!(read(bytes).is_ok());
    let mut bad = bytes.to_vec();
    for i in 0..bytes.len() {
        for &flip in flips {
            bad[i] ^= flip;
            assert!(read(&bad).is_err(), "byte {i} ^ {flip:#x} accepted");
            bad[i] ^= flip;
        }
    }
}

#[test]
fn a_snapshot_cut_at_any_length_is_refused() {
    every_cut_and_a_longer_file_are_refused(&small_snapshot_bytes(), |b| {
        BatchSnapshot::from_bytes(b).map(|_| ())
    });
}

/// Every prefix of `bytes` fails to `read` as a cut file (too short, a broken magic or a
/// checksum that no longer matches), and so does `bytes` with one byte more.
fn every_cut_and_a_longer_file_are_refused(
    bytes: &[u8],
    read: impl Fn(&[u8]) -> Result<(), SnapshotError>,
) {
    for n in 0..bytes.len() {
        let err = read(&bytes[..n]).unwrap_err();
        assert!(
            matches!(
                err,
                SnapshotError::Truncated { .. }
                    | SnapshotError::WrongMagic { .. }
                    | SnapshotError::ChecksumMismatch { .. }
            ),
            "cut at {n}: {err}"
        );
    }
    let mut longer = bytes.to_vec();
    longer.push(0);
    assert!(read(&longer).is_err());
}

#[test]
fn a_newer_version_or_a_foreign_file_is_named_in_the_error() {
    let mut bytes = small_snapshot_bytes();
    bytes[8..12].copy_from_slice(&(BATCH_SNAPSHOT_VERSION + 1).to_le_bytes());
    let err = BatchSnapshot::from_bytes(&bytes).unwrap_err();
    assert_eq!(
        err,
        SnapshotError::UnsupportedVersion {
            found: BATCH_SNAPSHOT_VERSION + 1,
            supported: BATCH_SNAPSHOT_VERSION
        }
    );
    assert!(err.to_string().contains("version 3"), "{err}");
    let err = BatchSnapshot::from_bytes(b"PK\x03\x04 a zip file, say").unwrap_err();
    assert!(matches!(err, SnapshotError::WrongMagic { .. }), "{err}");
}

/// Re-frames a changed body with a valid checksum, so only the content checks stand.
fn reframed(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut body = snapshot::unframe(bytes, &BATCH_SNAPSHOT_MAGIC, BATCH_SNAPSHOT_VERSION, "x")
        .unwrap()
        .to_vec();
    edit(&mut body);
    snapshot::frame(&BATCH_SNAPSHOT_MAGIC, BATCH_SNAPSHOT_VERSION, &body)
}

#[test]
fn well_framed_but_impossible_content_is_refused() {
    let bytes = small_snapshot_bytes();
    // Body: fingerprint (8), model count (8), then the sedan's mass.
    let negative_mass = reframed(&bytes, |b| {
        b[16..24].copy_from_slice(&(-1.0f64).to_le_bytes())
    });
    let err = BatchSnapshot::from_bytes(&negative_mass).unwrap_err();
    assert!(err.to_string().contains("mass"), "{err}");
    // The last 8 bytes of the body are the last wheel's spin rate: make the state NaN
    // elsewhere, in the first row's position x (right after the row header and controls).
    let body_len = snapshot::unframe(&bytes, &BATCH_SNAPSHOT_MAGIC, BATCH_SNAPSHOT_VERSION, "x")
        .unwrap()
        .len();
    let state_bytes = state_len();
    let pos_x = body_len - state_bytes;
    let nan_state = reframed(&bytes, |b| {
        b[pos_x..pos_x + 8].copy_from_slice(&f64::NAN.to_le_bytes())
    });
    let err = BatchSnapshot::from_bytes(&nan_state).unwrap_err();
    assert!(err.to_string().contains("not finite"), "{err}");
    // A row pointing at a model that does not exist.
    let model_at = body_len - state_bytes - snapshot::CONTROLS_BYTES - 4;
    let bad_model = reframed(&bytes, |b| {
        b[model_at..model_at + 4].copy_from_slice(&7u32.to_le_bytes())
    });
    let err = BatchSnapshot::from_bytes(&bad_model).unwrap_err();
    assert!(err.to_string().contains("model 7"), "{err}");
}

fn state_len() -> usize {
    let mut w = snapshot::Writer::new();
    snapshot::write_state(&mut w, &VehicleState::default());
    w.into_bytes().len()
}

#[test]
fn a_vehicle_snapshot_holds_its_controls_and_its_clock() {
    let terrain = scenes::demo();
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    car.set_controls(Controls {
        throttle: 0.8,
        steer: 0.3,
        ..Controls::default()
    })
    .unwrap();
    // Frame times that leave a remainder in the accumulator.
    for _ in 0..50 {
        car.advance(&terrain, 1.0 / 61.0);
    }
    let snap = car.snapshot();
    let alpha = car.interpolation_alpha();
    assert!(alpha > 0.0, "the accumulator holds part of a step");
    let mut later = car.clone();
    for _ in 0..100 {
        later.advance(&terrain, 1.0 / 61.0);
    }
    // Meanwhile the original is driven elsewhere with other controls.
    car.set_controls(Controls::default()).unwrap();
    car.advance(&terrain, 0.013);
    car.restore(&snap);
    assert_eq!(car.controls(), snap.controls);
    assert_eq!(car.interpolation_alpha(), alpha);
    let mut fresh = Vehicle::from_snapshot(&snap);
    for _ in 0..100 {
        car.advance(&terrain, 1.0 / 61.0);
        fresh.advance(&terrain, 1.0 / 61.0);
    }
    assert_eq!(car.state.bit_hash(), later.state.bit_hash());
    assert_eq!(fresh.state.bit_hash(), later.state.bit_hash());
    assert_eq!(fresh.interpolation_alpha(), later.interpolation_alpha());
}

#[test]
fn a_batch_reports_the_stability_warnings_of_its_models() {
    let mut b = Batch::new(Arc::new(rollcage::Terrain::flat()));
    b.add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let mut stiff = VehicleParams::sedan();
    stiff.suspension_frequency_hz = 8.0;
    let m = b.add_model(VehicleModel::new(stiff).unwrap()).unwrap();
    assert!(b.stability_warnings(1.0 / 240.0).is_empty());
    let w = b.stability_warnings(1.0 / 30.0);
    assert!(!w.is_empty());
    assert!(
        w.iter().all(|(id, _)| *id == m),
        "only the stiff model warns"
    );
}

// ---------------------------------------------------------------------------------
// A single vehicle through bytes.

/// Controls that change along the run (throttle, steering both ways, a brake, the
/// handbrake and reverse), so the held controls matter at the restore.
fn controls_at(i: usize) -> Controls {
    let t = i as f64;
    Controls {
        throttle: 0.5 + 0.5 * (t * 0.013).sin(),
        brake: if i % 200 > 180 { 0.6 } else { 0.0 },
        steer: (t * 0.007).sin(),
        handbrake: if i % 330 > 320 { 1.0 } else { 0.0 },
        reverse: (700..760).contains(&i),
    }
}

/// Frame `i` of a render loop with uneven frame times: a fixed frame of 4 substeps
/// every third call, otherwise `advance` by frame times that are no multiple of the
/// 1/240 s fixed step, so the accumulator is rarely empty.
fn drive_frame(car: &mut Vehicle, terrain: &Terrain, i: usize) {
    if i % 50 == 0 {
        car.set_controls(controls_at(i)).unwrap();
    }
    if i % 3 == 0 {
        car.step_frame(terrain, 1.0 / 60.0, 4).unwrap();
    } else {
        car.advance(terrain, 1.0 / 61.0 + 0.0007 * (i % 5) as f64);
    }
}

fn driven_car(terrain: &Terrain) -> Vehicle {
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(terrain, -20.0, 5.0, 0.3, 0.0);
    car.set_fixed_step(1.0 / 240.0).unwrap();
    car
}

#[test]
fn a_thousand_frames_equal_five_hundred_a_byte_restore_into_a_fresh_vehicle_and_five_hundred() {
    let terrain = scenes::demo();
    let mut straight = driven_car(&terrain);
    for i in 0..1000 {
        drive_frame(&mut straight, &terrain, i);
    }

    // The first half in a vehicle that is gone before the second half starts.
    let (half_way, bytes) = {
        let mut first = driven_car(&terrain);
        for i in 0..500 {
            drive_frame(&mut first, &terrain, i);
        }
        // The clock is part of what is saved: the accumulator holds part of a step.
        assert!(
            first.interpolation_alpha() > 0.05,
            "{}",
            first.interpolation_alpha()
        );
        (first.state, first.to_bytes())
    };
    let mut second = Vehicle::from_bytes(&bytes).unwrap();
    assert_eq!(second.state.bit_hash(), half_way.bit_hash());
    for i in 500..1000 {
        drive_frame(&mut second, &terrain, i);
    }

    assert_eq!(second.state.bit_hash(), straight.state.bit_hash());
    assert_eq!(
        format!("{:?}", second.state),
        format!("{:?}", straight.state)
    );
    assert_eq!(second.controls(), straight.controls());
    assert_eq!(
        second.interpolation_alpha().to_bits(),
        straight.interpolation_alpha().to_bits()
    );
    assert_eq!(second.to_bytes(), straight.to_bytes(), "the whole vehicle");
    // The second half went somewhere (the test is not comparing two rests).
    assert!((straight.state.position_w - half_way.position_w).length() > 5.0);

    // And the accumulator matters: the same restore with an emptied clock ends elsewhere.
    let mut snap = VehicleSnapshot::from_bytes(&bytes).unwrap();
    snap.clock = FixedStepClock::new(snap.clock.dt(), snap.clock.max_steps_per_frame()).unwrap();
    let mut no_clock = Vehicle::from_snapshot(&snap);
    for i in 500..1000 {
        drive_frame(&mut no_clock, &terrain, i);
    }
    assert_ne!(no_clock.state.bit_hash(), straight.state.bit_hash());
}

#[test]
fn a_vehicle_snapshot_round_trips_every_preset_and_reading_exactly() {
    let terrain = scenes::demo();
    for name in VehicleParams::PRESETS {
        for (paper, discs) in [(false, false), (true, false), (false, true)] {
            let mut p = VehicleParams::preset(name).unwrap();
            if paper {
                p.readings = ModelReadings::paper();
            }
            if discs {
                p.readings.ground_plane = GroundPlaneReading::WheelDisc;
            }
            let mut car = Vehicle::new(p.clone()).unwrap();
            car.place_on_ground(&terrain, 10.0, -3.0, 1.0, 0.2);
            car.set_controls(Controls {
                throttle: 0.7,
                steer: -0.4,
                reverse: paper,
                ..Controls::default()
            })
            .unwrap();
            car.set_fixed_step(1.0 / 120.0).unwrap();
            for _ in 0..40 {
                car.advance(&terrain, 0.0123);
            }
            let bytes = car.to_bytes();
            let back = VehicleSnapshot::from_bytes(&bytes).unwrap();
            assert_eq!(back, car.snapshot(), "{name} paper={paper} discs={discs}");
            assert_eq!(back.model.params(), &p);
            assert_eq!(back.clock.accumulated(), car.snapshot().clock.accumulated());
            assert_eq!(Vehicle::from_bytes(&bytes).unwrap().to_bytes(), bytes);
            // Size: the frame, the parameters, controls, state and 20 bytes of clock
            // (1222 bytes, as docs/reliability.md says).
            assert_eq!(bytes.len(), 1222);
            assert_eq!(
                bytes.len(),
                snapshot::FRAME_OVERHEAD
                    + params_len()
                    + snapshot::CONTROLS_BYTES
                    + state_len()
                    + 20
            );
        }
    }
}

fn params_len() -> usize {
    let mut w = snapshot::Writer::new();
    snapshot::write_params(&mut w, &VehicleParams::sedan());
    w.into_bytes().len()
}

fn small_vehicle_bytes() -> Vec<u8> {
    let terrain = Terrain::flat();
    let mut car = Vehicle::new(VehicleParams::buggy()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    car.set_controls(Controls::throttle(0.5)).unwrap();
    for _ in 0..9 {
        car.advance(&terrain, 1.0 / 70.0);
    }
    assert!(car.interpolation_alpha() > 0.0);
    car.to_bytes()
}

#[test]
fn every_one_byte_change_of_a_vehicle_snapshot_is_refused() {
    let bytes = small_vehicle_bytes();
    assert!(Vehicle::from_bytes(&bytes).is_ok());
    // Every byte, every other value it could hold.
    let all: Vec<u8> = (1..=255).collect();
    every_byte_changed_is_refused(&bytes, &all, |b| VehicleSnapshot::from_bytes(b).map(|_| ()));
}

#[test]
fn a_vehicle_snapshot_cut_at_any_length_or_lengthened_is_refused() {
    every_cut_and_a_longer_file_are_refused(&small_vehicle_bytes(), |b| {
        Vehicle::from_bytes(b).map(|_| ())
    });
}

#[test]
fn a_batch_snapshot_is_not_a_vehicle_snapshot_nor_the_other_way_round() {
    let batch = small_snapshot_bytes();
    let err = Vehicle::from_bytes(&batch).unwrap_err();
    assert_eq!(
        err,
        SnapshotError::WrongKind {
            expected: "rollcage vehicle snapshot",
            found: "rollcage batch snapshot"
        }
    );
    assert_eq!(
        err.to_string(),
        "this is a rollcage batch snapshot, not a rollcage vehicle snapshot"
    );
    let err = BatchSnapshot::from_bytes(&small_vehicle_bytes()).unwrap_err();
    assert!(matches!(err, SnapshotError::WrongKind { .. }), "{err}");
    let err = Vehicle::from_bytes(b"").unwrap_err();
    assert!(matches!(err, SnapshotError::WrongMagic { .. }), "{err}");
    let mut newer = small_vehicle_bytes();
    newer[8..12].copy_from_slice(&(VEHICLE_SNAPSHOT_VERSION + 1).to_le_bytes());
    assert_eq!(
        Vehicle::from_bytes(&newer).unwrap_err(),
        SnapshotError::UnsupportedVersion {
            found: VEHICLE_SNAPSHOT_VERSION + 1,
            supported: VEHICLE_SNAPSHOT_VERSION
        }
    );
}

/// Re-frames a changed vehicle body with a valid checksum.
fn vehicle_reframed(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut body = snapshot::unframe(
        bytes,
        &VEHICLE_SNAPSHOT_MAGIC,
        VEHICLE_SNAPSHOT_VERSION,
        "x",
    )
    .unwrap()
    .to_vec();
    edit(&mut body);
    snapshot::frame(&VEHICLE_SNAPSHOT_MAGIC, VEHICLE_SNAPSHOT_VERSION, &body)
}

#[test]
fn a_well_framed_vehicle_snapshot_with_impossible_content_is_refused() {
    let bytes = small_vehicle_bytes();
    let snap = VehicleSnapshot::from_bytes(&bytes).unwrap();
    let dt = snap.clock.dt();
    let body_len = bytes.len() - snapshot::FRAME_OVERHEAD;
    // Body: params | controls | state | dt f64 | max steps u32 | accumulated f64.
    let (acc_at, dt_at) = (body_len - 8, body_len - 20);
    let controls_at = params_len();
    let state_at = controls_at + snapshot::CONTROLS_BYTES;
    let f64_at =
        |at: usize, v: f64| move |b: &mut Vec<u8>| b[at..at + 8].copy_from_slice(&v.to_le_bytes());
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (vehicle_reframed(&bytes, f64_at(0, -1.0)), "mass"),
        (
            vehicle_reframed(&bytes, f64_at(controls_at, 2.0)),
            "out of its range",
        ),
        (
            vehicle_reframed(&bytes, f64_at(controls_at + 16, f64::NAN)),
            "NaN",
        ),
        (
            vehicle_reframed(&bytes, f64_at(state_at, f64::INFINITY)),
            "not finite",
        ),
        (vehicle_reframed(&bytes, f64_at(acc_at, dt)), "accumulated"),
        (
            vehicle_reframed(&bytes, f64_at(acc_at, -1e-12)),
            "accumulated",
        ),
        (
            vehicle_reframed(&bytes, f64_at(acc_at, f64::NAN)),
            "accumulated",
        ),
        (vehicle_reframed(&bytes, f64_at(dt_at, 0.0)), "time step"),
        (vehicle_reframed(&bytes, f64_at(dt_at, 1.0)), "time step"),
        (vehicle_reframed(&bytes, |b| b.push(0)), "unexpected byte"),
        (
            vehicle_reframed(&bytes, |b| b.truncate(b.len() - 1)),
            "truncated",
        ),
    ];
    for (bad, needle) in cases {
        let err = Vehicle::from_bytes(&bad).unwrap_err();
        assert!(err.to_string().contains(needle), "{needle}: {err}");
    }
}

/// A batch of exact values (no step, no trigonometry in the cars): two models, three
/// cars, one removed so the id table has a free slot, controls set, on the demo scene
/// (heightfield, friction map, ramps and boxes).
fn fixed_batch() -> Batch {
    let mut b = Batch::new(Arc::new(scenes::demo()));
    let sedan = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let buggy = b
        .add_model(VehicleModel::new(VehicleParams::buggy()).unwrap())
        .unwrap();
    let mut state = VehicleState::at_rest(
        rollcage::Vec3::new(1.5, -2.25, 0.75),
        rollcage::Quat {
            x: 0.0,
            y: 0.0,
            z: 0.6,
            w: 0.8,
        },
    );
    state.velocity_w = rollcage::Vec3::new(3.0, -0.5, 0.125);
    state.time = 2.5;
    state.chassis_contacts = 3;
    state.wheels[1].in_contact = true;
    state.wheels[1].load = 4321.0;
    state.wheels[3].spin_rate = -7.75;
    let a = b.add(sedan, state).unwrap();
    state.position_w.x = 20.0;
    let gone = b.add(buggy, state).unwrap();
    state.position_w.y = 30.0;
    let c = b.add(buggy, state).unwrap();
    b.remove(gone).unwrap();
    b.set_controls(a, Controls::throttle(0.5)).unwrap();
    b.set_controls(
        c,
        Controls {
            brake: 0.25,
            steer: -0.375,
            reverse: true,
            ..Controls::default()
        },
    )
    .unwrap();
    b
}

/// The byte format is the same on every machine: explicit little-endian, nothing of the
/// host's byte order or word size. `make cross-test` runs this on big-endian s390x and on
/// aarch64. The pinned values change with the format (then also the version), the
/// presets' parameters or the demo scene; update them only for such a reason.
#[test]
fn snapshot_bytes_are_the_same_on_every_platform() {
    let bytes = fixed_batch().snapshot().to_bytes();
    assert_eq!(&bytes[..8], b"RCBATCH\0");
    assert_eq!(&bytes[8..12], &[2, 0, 0, 0], "version 2, little-endian");
    let body_len = (bytes.len() - 28) as u64;
    assert_eq!(&bytes[12..20], &body_len.to_le_bytes());
    let got = (
        bytes.len(),
        snapshot::fnv1a(&bytes),
        snapshot::terrain_fingerprint(&scenes::demo()),
    );
    assert_eq!(
        got,
        (2468, 0x9d37_f444_753c_07d7, 0x7f5e_d6d2_bacc_b446),
        "(length, FNV-1a of the bytes, demo terrain fingerprint) as {got:#x?}"
    );
    // And the bytes read back to the same batch.
    let back = BatchSnapshot::from_bytes(&bytes).unwrap();
    assert_eq!(back.to_bytes(), bytes);
}

/// `bytes` (a version-2 snapshot of `magic`) as version 1 wrote it: each parameter
/// block, which starts at one of `params_at` (offsets in the body), without the two
/// anti-roll bar values (16 bytes) at its end.
fn as_version_1(bytes: &[u8], magic: &[u8; 8], params_at: &[usize]) -> Vec<u8> {
    let body = snapshot::unframe(bytes, magic, 2, "x").unwrap();
    let n = params_len();
    let mut old = Vec::new();
    let mut from = 0;
    for &at in params_at {
        old.extend_from_slice(&body[from..at + n - 16]);
        from = at + n;
    }
    old.extend_from_slice(&body[from..]);
    snapshot::frame(magic, 1, &old)
}

#[test]
fn a_car_keeps_its_anti_roll_bars_through_a_snapshot_and_a_version_1_file_reads_as_one_without() {
    let terrain = scenes::demo();
    let drive = |p: VehicleParams| {
        let mut car = Vehicle::new(p).unwrap();
        car.place_on_ground(&terrain, 10.0, -3.0, 1.0, 0.2);
        car.set_controls(Controls {
            throttle: 0.7,
            steer: -0.4,
            ..Controls::default()
        })
        .unwrap();
        for _ in 0..40 {
            car.advance(&terrain, 0.0123);
        }
        car
    };
    let barred = VehicleParams {
        anti_roll_stiffness_front: 25_000.0,
        anti_roll_stiffness_rear: 8_000.0,
        ..VehicleParams::suv()
    };
    let car = drive(barred.clone());
    let back = Vehicle::from_bytes(&car.to_bytes()).unwrap();
    assert_eq!(back.params(), &barred);
    assert_eq!(back.to_bytes(), car.to_bytes());
    // A file written before the bars (version 1: the parameters end 16 bytes sooner) is
    // the same car without them, written again as version 2.
    let plain = drive(VehicleParams::suv());
    let old = as_version_1(&plain.to_bytes(), &VEHICLE_SNAPSHOT_MAGIC, &[0]);
    assert_eq!(old.len(), plain.to_bytes().len() - 16);
    assert_eq!(
        Vehicle::from_bytes(&old).unwrap().to_bytes(),
        plain.to_bytes()
    );
    // A batch snapshot of version 1 likewise: after the terrain fingerprint (8) and the
    // model count (8), each model's parameters.
    let batch = fixed_batch();
    let n_models = batch.models().len();
    let at: Vec<usize> = (0..n_models).map(|k| 16 + k * params_len()).collect();
    let old = as_version_1(&batch.snapshot().to_bytes(), &BATCH_SNAPSHOT_MAGIC, &at);
    let back = BatchSnapshot::from_bytes(&old).unwrap();
    assert_eq!(back.to_bytes(), batch.snapshot().to_bytes());
}
