//! The C ABI under bad input: null pointers, stale and invented handles, wrong struct
//! sizes, short or misaligned buffers, NaN and infinite numbers each return their error
//! code with a message; nothing panics (`RC_STATUS_INTERNAL` never comes back) and a
//! failed call changes nothing. The random part runs `ROLLCAGE_FUZZ_CASES` calls
//! (default 20 000; `make fuzz` runs more) from a fixed seed, so a failure reproduces.
//!
//! The only inputs not tried are the ones the ABI documents as the caller's promise:
//! a non-null pointer that does not address the bytes it claims.

use std::ffi::{c_char, CStr};

use rollcage_ffi::*;

mod common;
use common::*;

fn hash(w: RcWorld) -> u64 {
    let mut h = 0;
    // SAFETY: valid out pointer.
    expect(
        unsafe { rc_world_state_hash(w, &mut h) },
        RcStatus::Ok,
        "hash",
    );
    h
}

const DT: f64 = 1.0 / 240.0;

#[test]
fn a_destroyed_or_invented_handle_is_refused_by_every_world_call() {
    let _g = serial();
    let w = create("flat");
    expect(rc_world_set_vehicle_count(w, 1), RcStatus::Ok, "count");
    let saved = save(w, 0);
    expect(rc_world_destroy(w), RcStatus::Ok, "destroy");
    let mut st = RcVehicleState::default();
    let mut p = RcParams::default();
    let c = RcControls::default();
    let mut n = 0u32;
    let mut h = 0u64;
    let mut a = 0.0;
    let mut poses = [0.0; RC_POSE_DOUBLES];
    let mut text = [0 as c_char; 64];
    for handle in [w, 0, 0xdead_beef, w ^ 0x0001_0000, u32::MAX] {
        let bad = RcStatus::InvalidHandle;
        // SAFETY: every pointer below is valid for its size.
        unsafe {
            expect(rc_world_destroy(handle), bad, "destroy");
            expect(rc_world_step(handle, DT, 1), bad, "step");
            expect(rc_world_set_vehicle_count(handle, 1), bad, "count");
            expect(rc_world_vehicle_count(handle, &mut n), bad, "get count");
            expect(
                rc_vehicle_place(handle, 0, 0.0, 0.0, 0.0, 0.0),
                bad,
                "place",
            );
            expect(
                rc_vehicle_set_controls(handle, 0, &c, size_of::<RcControls>()),
                bad,
                "controls",
            );
            expect(
                rc_vehicle_get_state(handle, 0, &mut st, size_of::<RcVehicleState>()),
                bad,
                "state",
            );
            expect(
                rc_world_get_params(handle, &mut p, size_of::<RcParams>()),
                bad,
                "get params",
            );
            expect(rc_world_state_hash(handle, &mut h), bad, "hash");
            let sedan = RcParams::default();
            expect(
                rc_world_add_model(handle, &sedan, size_of::<RcParams>(), &mut n),
                bad,
                "add model",
            );
            expect(rc_world_model_count(handle, &mut n), bad, "model count");
            expect(rc_vehicle_set_model(handle, 0, 0), bad, "set model");
            expect(rc_vehicle_model(handle, 0, &mut n), bad, "vehicle model");
            expect(rc_world_set_vehicle_contact(handle, 1), bad, "set contact");
            expect(
                rc_world_reserve_contact_pairs(handle, 8),
                bad,
                "reserve pairs",
            );
            let mut on = 0;
            expect(rc_world_vehicle_contact(handle, &mut on), bad, "contact");
            expect(
                rc_vehicle_contact_points(handle, 0, &mut n),
                bad,
                "contact points",
            );
            let (mut nv, mut nt) = (0, 0);
            expect(
                rc_world_terrain_mesh_size(handle, &mut nv, &mut nt),
                bad,
                "mesh size",
            );
            expect(
                rc_world_terrain_mesh(handle, std::ptr::null_mut(), 0, std::ptr::null_mut(), 0),
                bad,
                "mesh",
            );
            expect(
                rc_world_terrain_mesh_surfaces(handle, std::ptr::null_mut(), 0),
                bad,
                "mesh surfaces",
            );
            expect(
                rc_vehicle_place_below(handle, 0, 0.0, 0.0, 1.0, 0.0, 0.0),
                bad,
                "place below",
            );
            let mut mp = RcParams::default();
            expect(
                rc_world_get_model_params(handle, 0, &mut mp, size_of::<RcParams>()),
                bad,
                "get model params",
            );
            expect(
                rc_world_set_model_params(handle, 0, &mp, size_of::<RcParams>()),
                bad,
                "set model params",
            );
            expect(rc_world_advance(handle, 0.1, &mut n), bad, "advance");
            expect(rc_world_interpolation_alpha(handle, &mut a), bad, "alpha");
            expect(rc_world_set_fixed_step(handle, DT), bad, "fixed step");
            expect(
                rc_world_write_poses(handle, 1.0, poses.as_mut_ptr(), poses.len()),
                bad,
                "poses",
            );
            expect(
                rc_world_stability_warnings(handle, DT, &mut n, text.as_mut_ptr(), text.len()),
                bad,
                "stability",
            );
            let mut bytes = [0u8; RC_VEHICLE_SNAPSHOT_BYTES];
            let mut len = 0usize;
            expect(
                rc_vehicle_save(handle, 0, bytes.as_mut_ptr(), bytes.len(), &mut len),
                bad,
                "save",
            );
            expect(
                rc_vehicle_restore(handle, 0, saved.as_ptr(), saved.len()),
                bad,
                "restore",
            );
        }
    }
}

#[test]
fn null_pointers_and_wrong_sizes_are_refused_with_their_codes() {
    let _g = serial();
    let w = create("flat");
    expect(rc_world_set_vehicle_count(w, 1), RcStatus::Ok, "count");
    let before = hash(w);
    let mut st = RcVehicleState::default();
    let c = RcControls::default();
    let mut p = RcParams::default();
    let null_state: *mut RcVehicleState = std::ptr::null_mut();
    let sizes = |right: usize| [0, 1, right - 8, right - 1, right + 1, right + 8, usize::MAX];
    // SAFETY: non-null pointers below are valid for their true size; the library must
    // refuse a wrong `size` before it reads or writes.
    unsafe {
        for size in sizes(size_of::<RcVehicleState>()) {
            expect(
                rc_vehicle_get_state(w, 0, &mut st, size),
                RcStatus::WrongSize,
                "state size",
            );
        }
        for size in sizes(size_of::<RcControls>()) {
            expect(
                rc_vehicle_set_controls(w, 0, &c, size),
                RcStatus::WrongSize,
                "controls size",
            );
        }
        for size in sizes(size_of::<RcParams>()) {
            expect(
                rc_world_get_params(w, &mut p, size),
                RcStatus::WrongSize,
                "params size",
            );
            expect(
                rc_params_validate(&p, size),
                RcStatus::WrongSize,
                "validate size",
            );
        }
        let np = RcStatus::NullPointer;
        expect(
            rc_vehicle_get_state(w, 0, null_state, size_of::<RcVehicleState>()),
            np,
            "state",
        );
        expect(
            rc_vehicle_set_controls(w, 0, std::ptr::null(), size_of::<RcControls>()),
            np,
            "controls",
        );
        expect(
            rc_world_set_params(w, std::ptr::null(), size_of::<RcParams>()),
            np,
            "params",
        );
        expect(rc_world_vehicle_count(w, std::ptr::null_mut()), np, "count");
        expect(rc_world_state_hash(w, std::ptr::null_mut()), np, "hash");
        expect(
            rc_world_vehicle_contact(w, std::ptr::null_mut()),
            np,
            "contact",
        );
        expect(
            rc_vehicle_contact_points(w, 0, std::ptr::null_mut()),
            np,
            "contact points",
        );
        let mut n = 0;
        expect(
            rc_world_terrain_mesh_size(w, std::ptr::null_mut(), &mut n),
            np,
            "mesh size",
        );
        expect(
            rc_world_interpolation_alpha(w, std::ptr::null_mut()),
            np,
            "alpha",
        );
        expect(
            rc_world_write_poses(w, 1.0, std::ptr::null_mut(), 35),
            np,
            "poses",
        );
        expect(rc_world_create(std::ptr::null(), 0, &mut 0), np, "scene");
        expect(
            rc_world_create(c"flat".as_ptr(), 4, std::ptr::null_mut()),
            np,
            "out",
        );
        expect(
            rc_canonical_run_hash(0, std::ptr::null_mut()),
            np,
            "canonical",
        );
        expect(
            rc_world_stability_warnings(w, DT, std::ptr::null_mut(), std::ptr::null_mut(), 0),
            np,
            "stability count",
        );
        expect(
            rc_world_set_autopilot(w, 0, 1, std::ptr::null(), 4, 5.0),
            np,
            "autopilot path",
        );
        let mut h = 0;
        expect(
            rc_canonical_run_hash(rc_canonical_run_count(), &mut h),
            RcStatus::IndexOutOfRange,
            "canonical index",
        );
    }
    assert_eq!(hash(w), before, "failed calls changed the world");
    expect(rc_world_destroy(w), RcStatus::Ok, "destroy");
}

#[test]
fn the_stability_check_is_reachable_through_the_c_abi() {
    let _g = serial();
    let w = create("flat");
    let mut n = 99u32;
    let mut text = [0 as c_char; 1024];
    // SAFETY: valid pointers and lengths.
    unsafe {
        expect(
            rc_world_stability_warnings(w, DT, &mut n, text.as_mut_ptr(), text.len()),
            RcStatus::Ok,
            "sedan at 240 Hz",
        );
        assert_eq!(n, 0);
        assert_eq!(text[0], 0, "empty text when there is nothing to say");
        let mut p = RcParams::default();
        expect(
            rc_world_get_params(w, &mut p, size_of::<RcParams>()),
            RcStatus::Ok,
            "params",
        );
        p.suspension_frequency_hz = 8.0;
        expect(
            rc_world_set_params(w, &p, size_of::<RcParams>()),
            RcStatus::Ok,
            "stiff",
        );
        expect(
            rc_world_stability_warnings(w, 1.0 / 30.0, &mut n, text.as_mut_ptr(), text.len()),
            RcStatus::Ok,
            "stiff at 30 Hz",
        );
        assert!(n >= 1);
        let s = CStr::from_ptr(text.as_ptr()).to_str().unwrap();
        assert!(s.contains("suspension too stiff"), "{s}");
        assert_eq!(s.lines().count(), n as usize);
        // The count alone, without a buffer.
        let mut m = 0;
        expect(
            rc_world_stability_warnings(w, 1.0 / 30.0, &mut m, std::ptr::null_mut(), 0),
            RcStatus::Ok,
            "count only",
        );
        assert_eq!(m, n);
        // A buffer one byte short is refused and left alone.
        let mut short = [0x55 as c_char; 1024];
        let mut k = 7u32;
        expect(
            rc_world_stability_warnings(w, 1.0 / 30.0, &mut k, short.as_mut_ptr(), s.len()),
            RcStatus::BufferTooSmall,
            "short text",
        );
        assert_eq!(k, 7, "count untouched on failure");
        assert!(short.iter().all(|&b| b == 0x55));
        expect(
            rc_world_stability_warnings(w, f64::NAN, &mut k, std::ptr::null_mut(), 0),
            RcStatus::InvalidArgument,
            "NaN dt",
        );
    }
    expect(rc_world_destroy(w), RcStatus::Ok, "destroy");
}

#[test]
fn the_contact_report_is_sized_by_a_query_and_refuses_short_or_mis_sized_buffers() {
    let _g = serial();
    let w = create("flat");
    let size = size_of::<RcVehicleContactPair>();
    // SAFETY: pointers are valid or null as each case states; lengths are the buffers'.
    unsafe {
        expect(rc_world_set_vehicle_count(w, 2), RcStatus::Ok, "count");
        // Side by side, 1.5 m apart: the 1.84 m wide boxes overlap.
        expect(
            rc_vehicle_place(w, 1, 0.0, 1.5, 0.0, 0.0),
            RcStatus::Ok,
            "place",
        );
        expect(rc_world_set_vehicle_contact(w, 1), RcStatus::Ok, "contact");
        // The count alone (`out` null).
        let count = |what: &str| {
            let mut n = 7u32;
            expect(
                rc_world_vehicle_contact_pairs(w, &mut n, std::ptr::null_mut(), 0, 0),
                RcStatus::Ok,
                what,
            );
            n
        };
        assert_eq!(
            count("query before a step"),
            0,
            "no pairs before the first step"
        );
        expect(rc_world_step(w, 1.0 / 240.0, 1), RcStatus::Ok, "step");
        expect(
            rc_world_vehicle_contact_pairs(w, std::ptr::null_mut(), std::ptr::null_mut(), 0, 0),
            RcStatus::NullPointer,
            "null count",
        );
        assert_eq!(count("query"), 1);
        let mut pairs = [RcVehicleContactPair {
            points: 99,
            ..RcVehicleContactPair::default()
        }; 2];
        for bad in [0, 1, size - 8, size - 1, size + 1, size + 8, usize::MAX] {
            let mut k = 7u32;
            expect(
                rc_world_vehicle_contact_pairs(w, &mut k, pairs.as_mut_ptr(), bad, 2),
                RcStatus::WrongSize,
                "pair size",
            );
            assert_eq!(k, 7, "count untouched on a wrong size");
        }
        let mut k = 7u32;
        expect(
            rc_world_vehicle_contact_pairs(w, &mut k, pairs.as_mut_ptr(), size, 0),
            RcStatus::BufferTooSmall,
            "short buffer",
        );
        assert_eq!(k, 1, "the count a buffer needs");
        assert!(pairs.iter().all(|p| p.points == 99), "nothing written");
        expect(
            rc_world_vehicle_contact_pairs(w, &mut k, pairs.as_mut_ptr(), size, 2),
            RcStatus::Ok,
            "read",
        );
        let p = pairs[0];
        assert_eq!((p.a, p.b, p.steps), (0, 1, 1));
        assert!(p.points >= 1 && p.points <= 8 && p.depth > 0.0, "{p:?}");
        // Overlapping side to side: the normal is world y, and the push on `a` (N s)
        // points along it, away from `b`.
        assert!(
            p.normal[1].abs() > 0.99 && p.impulse[1] * p.normal[1] > 0.0,
            "{p:?}"
        );
        assert_eq!(pairs[1].points, 99, "one pair written");
        let mut points = 0;
        expect(
            rc_vehicle_contact_points(w, 0, &mut points),
            RcStatus::Ok,
            "points",
        );
        assert_eq!(points, p.points);
        // Placed apart again: the report forgets the pair until the next step.
        expect(
            rc_vehicle_place(w, 1, 0.0, 10.0, 0.0, 0.0),
            RcStatus::Ok,
            "place",
        );
        assert_eq!(count("query after a place"), 0);
    }
    expect(rc_world_destroy(w), RcStatus::Ok, "destroy");
}

#[test]
fn a_nan_reverse_is_an_invalid_argument_and_keeps_the_previous_controls() {
    let _serial = serial();
    let w = create("flat");
    // SAFETY: valid world and struct pointers.
    unsafe {
        ok(rc_world_set_vehicle_count(w, 1), "count");
        ok(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "place");
        let backwards = RcControls {
            throttle: 1.0,
            reverse: 1.0,
            ..RcControls::default()
        };
        ok(
            rc_vehicle_set_controls(w, 0, &backwards, size_of::<RcControls>()),
            "reverse",
        );
        for reverse in [f64::NAN, -f64::NAN] {
            let nan = RcControls {
                reverse,
                ..backwards
            };
            expect(
                rc_vehicle_set_controls(w, 0, &nan, size_of::<RcControls>()),
                RcStatus::InvalidArgument,
                "NaN reverse",
            );
            assert!(message().contains("reverse"), "{}", message());
        }
        // The reverse gear held before is still held: the car backs away.
        ok(rc_world_step(w, 1.0 / 240.0, 240), "step");
        let mut st = RcVehicleState::default();
        ok(
            rc_vehicle_get_state(w, 0, &mut st, size_of::<RcVehicleState>()),
            "state",
        );
        assert!(st.forward_speed < -0.5, "{}", st.forward_speed);
        // Infinite values are not NaN: any non-zero value is reverse.
        let inf = RcControls {
            reverse: f64::INFINITY,
            ..backwards
        };
        ok(
            rc_vehicle_set_controls(w, 0, &inf, size_of::<RcControls>()),
            "infinite reverse",
        );
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn a_misaligned_autopilot_path_is_an_invalid_argument() {
    let _serial = serial();
    let w = create("flat");
    let path = [0.0f64, 0.0, 50.0, 0.0, 50.0, 50.0, 0.0, 50.0, 0.0];
    // SAFETY: valid world; the misaligned pointer addresses 8 * 8 readable bytes of
    // `path` (the call must refuse it before reading).
    unsafe {
        ok(rc_world_set_vehicle_count(w, 1), "count");
        let odd = path.as_ptr().cast::<u8>().add(1).cast::<f64>();
        expect(
            rc_world_set_autopilot(w, 0, 1, odd, 4, 10.0),
            RcStatus::InvalidArgument,
            "misaligned path_xy",
        );
        assert!(message().contains("path_xy"), "{}", message());
        assert!(message().contains("aligned"), "{}", message());
        expect(
            rc_world_set_autopilot(w, 0, 1, std::ptr::null(), 4, 10.0),
            RcStatus::NullPointer,
            "null path_xy",
        );
        ok(
            rc_world_set_autopilot(w, 0, 1, path.as_ptr(), 4, 10.0),
            "aligned path_xy",
        );
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn the_c_abi_computes_the_golden_hash_of_every_canonical_run() {
    let doc: serde_json::Value =
        serde_json::from_str(include_str!("../../rollcage/tests/golden.json")).unwrap();
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), rc_canonical_run_count() as usize);
    for (i, r) in runs.iter().enumerate() {
        // SAFETY: rc_canonical_run_name returns a static NUL-terminated string.
        let name = unsafe { CStr::from_ptr(rc_canonical_run_name(i as u32)) };
        assert_eq!(name.to_str().unwrap(), r["name"].as_str().unwrap());
        let mut h = 0u64;
        // SAFETY: valid out pointer.
        expect(
            unsafe { rc_canonical_run_hash(i as u32, &mut h) },
            RcStatus::Ok,
            "run",
        );
        assert_eq!(
            format!("0x{h:016x}"),
            r["hash"].as_str().unwrap(),
            "{name:?}"
        );
    }
}

/// Vehicle `index` of `w` as snapshot bytes, through the size query and the write.
fn save(w: RcWorld, index: u32) -> Vec<u8> {
    let mut len = 0usize;
    // SAFETY: null buffer (a size query) and a valid out pointer.
    let s = unsafe { rc_vehicle_save(w, index, std::ptr::null_mut(), 0, &mut len) };
    expect(s, RcStatus::Ok, "size query");
    assert_eq!(len, RC_VEHICLE_SNAPSHOT_BYTES);
    let mut bytes = vec![0u8; len];
    let mut written = 0usize;
    // SAFETY: the buffer holds `len` bytes.
    let s = unsafe { rc_vehicle_save(w, index, bytes.as_mut_ptr(), len, &mut written) };
    expect(s, RcStatus::Ok, "save");
    assert_eq!(written, len);
    bytes
}

fn restore(w: RcWorld, index: u32, bytes: &[u8]) -> RcStatus {
    // SAFETY: `bytes` is valid for its length.
    unsafe { rc_vehicle_restore(w, index, bytes.as_ptr(), bytes.len()) }
}

/// A world on the demo scene with three cars driving, advanced by frame times that
/// leave part of a step in the clock.
fn driving_world() -> RcWorld {
    let w = create("demo");
    // SAFETY: valid world and struct pointers.
    unsafe {
        expect(rc_world_set_vehicle_count(w, 3), RcStatus::Ok, "count");
        for i in 0..3u32 {
            expect(
                rc_vehicle_place(w, i, -30.0 + 12.0 * i as f64, 4.0, 0.2 * i as f64, 0.0),
                RcStatus::Ok,
                "place",
            );
            let c = RcControls {
                throttle: 0.4 + 0.2 * i as f64,
                steer: 0.3 - 0.3 * i as f64,
                reverse: if i == 2 { 1.0 } else { 0.0 },
                ..RcControls::default()
            };
            expect(
                rc_vehicle_set_controls(w, i, &c, size_of::<RcControls>()),
                RcStatus::Ok,
                "controls",
            );
        }
    }
    w
}

fn advance(w: RcWorld, frames: usize) {
    for k in 0..frames {
        let mut n = 0;
        // SAFETY: valid out pointer.
        let s = unsafe { rc_world_advance(w, 1.0 / 61.0 + 0.0011 * (k % 3) as f64, &mut n) };
        expect(s, RcStatus::Ok, "advance");
    }
}

fn state(w: RcWorld, index: u32) -> RcVehicleState {
    let mut st = RcVehicleState::default();
    // SAFETY: valid out pointer of the right size.
    let s = unsafe { rc_vehicle_get_state(w, index, &mut st, size_of::<RcVehicleState>()) };
    expect(s, RcStatus::Ok, "state");
    st
}

#[test]
fn a_vehicle_saved_and_restored_into_a_fresh_world_continues_bit_for_bit() {
    let _g = serial();
    let straight = driving_world();
    advance(straight, 300);

    let first = driving_world();
    advance(first, 150);
    let saved: Vec<Vec<u8>> = (0..3).map(|i| save(first, i)).collect();
    let mut alpha = 0.0;
    // SAFETY: valid out pointer.
    unsafe { rc_world_interpolation_alpha(first, &mut alpha) };
    assert!(alpha > 0.0, "the clock holds part of a step");
    expect(rc_world_destroy(first), RcStatus::Ok, "destroy");

    let second = create("demo");
    expect(rc_world_set_vehicle_count(second, 3), RcStatus::Ok, "count");
    for (i, bytes) in saved.iter().enumerate() {
        expect(restore(second, i as u32, bytes), RcStatus::Ok, "restore");
    }
    advance(second, 150);
    for i in 0..3 {
        let (a, b) = (state(straight, i), state(second, i));
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "vehicle {i}");
    }
    assert_eq!(hash(second), hash(straight));
    // The core reads what the C ABI wrote, and writes what the C ABI reads.
    let car = rollcage::Vehicle::from_bytes(&save(second, 1)).unwrap();
    assert_eq!(car.to_bytes(), save(second, 1));
    for w in [straight, second] {
        rc_world_destroy(w);
    }
}

#[test]
fn a_bad_vehicle_snapshot_or_buffer_is_refused_and_changes_nothing() {
    let _g = serial();
    let w = driving_world();
    advance(w, 20);
    let good = save(w, 1);
    advance(w, 7);
    let before = (hash(w), save(w, 0), save(w, 1), save(w, 2));
    let unchanged = |what: &str| {
        assert_eq!(
            (hash(w), save(w, 0), save(w, 1), save(w, 2)),
            before,
            "{what}"
        );
    };
    let mut buf = vec![0u8; RC_VEHICLE_SNAPSHOT_BYTES + 8];
    let mut len = 0usize;
    // SAFETY: every non-null pointer is valid for the length passed with it.
    unsafe {
        // Null pointers.
        expect(
            rc_vehicle_save(w, 0, buf.as_mut_ptr(), buf.len(), std::ptr::null_mut()),
            RcStatus::NullPointer,
            "save without out_len",
        );
        expect(
            rc_vehicle_restore(w, 0, std::ptr::null(), good.len()),
            RcStatus::NullPointer,
            "restore from null",
        );
        let mut p = RcParams::default();
        expect(
            rc_vehicle_snapshot_params(std::ptr::null(), 0, &mut p, size_of::<RcParams>()),
            RcStatus::NullPointer,
            "params from null",
        );
        expect(
            rc_vehicle_snapshot_params(
                good.as_ptr(),
                good.len(),
                std::ptr::null_mut(),
                size_of::<RcParams>(),
            ),
            RcStatus::NullPointer,
            "params into null",
        );
        expect(
            rc_vehicle_snapshot_params(
                good.as_ptr(),
                good.len(),
                &mut p,
                size_of::<RcParams>() - 8,
            ),
            RcStatus::WrongSize,
            "params size",
        );
        // Short buffers: the size comes back, nothing is written.
        for short in [0, 1, RC_VEHICLE_SNAPSHOT_BYTES - 1] {
            buf.fill(0xAA);
            len = 0;
            expect(
                rc_vehicle_save(w, 0, buf.as_mut_ptr(), short, &mut len),
                RcStatus::BufferTooSmall,
                "short buffer",
            );
            assert_eq!(len, RC_VEHICLE_SNAPSHOT_BYTES);
            assert!(buf.iter().all(|&b| b == 0xAA), "wrote into a short buffer");
        }
        // Index out of range.
        expect(
            rc_vehicle_save(w, 3, buf.as_mut_ptr(), buf.len(), &mut len),
            RcStatus::IndexOutOfRange,
            "save index",
        );
        expect(
            restore(w, 3, &good),
            RcStatus::IndexOutOfRange,
            "restore index",
        );
        // A longer buffer than needed is fine, and the size says how much was written.
        expect(
            rc_vehicle_save(w, 0, buf.as_mut_ptr(), buf.len(), &mut len),
            RcStatus::Ok,
            "long buffer",
        );
        assert_eq!(len, RC_VEHICLE_SNAPSHOT_BYTES);
        assert_eq!(&buf[..len], &before.1[..]);
        // Absurd lengths are refused before anything is read.
        expect(
            rc_vehicle_restore(w, 0, good.as_ptr(), usize::MAX),
            RcStatus::InvalidSnapshot,
            "SIZE_MAX",
        );
    }
    unchanged("after the pointer and buffer checks");
    // Corrupt bytes: every single-byte change, every cut, one byte more.
    for i in 0..good.len() {
        let mut bad = good.clone();
        bad[i] ^= 0x21;
        expect(
            restore(w, 1, &bad),
            RcStatus::InvalidSnapshot,
            "changed byte",
        );
    }
    for n in 0..good.len() {
        expect(restore(w, 1, &good[..n]), RcStatus::InvalidSnapshot, "cut");
    }
    let mut longer = good.clone();
    longer.push(0);
    expect(restore(w, 1, &longer), RcStatus::InvalidSnapshot, "longer");
    assert!(message().contains("unexpected byte"), "{}", message());
    expect(
        restore(w, 1, b"RCBATCH\0 and more"),
        RcStatus::InvalidSnapshot,
        "batch",
    );
    assert!(message().contains("batch snapshot"), "{}", message());
    // A snapshot of another model: refused until the world has those parameters.
    let other = create("demo");
    let suv = "suv";
    let mut p = RcParams::default();
    // SAFETY: valid pointers and sizes.
    unsafe {
        expect(rc_world_set_vehicle_count(other, 1), RcStatus::Ok, "count");
        expect(
            rc_params_preset(
                suv.as_ptr().cast(),
                suv.len(),
                &mut p,
                size_of::<RcParams>(),
            ),
            RcStatus::Ok,
            "suv",
        );
        expect(
            rc_world_set_params(other, &p, size_of::<RcParams>()),
            RcStatus::Ok,
            "set",
        );
    }
    let suv_car = save(other, 0);
    expect(
        restore(w, 1, &suv_car),
        RcStatus::InvalidParams,
        "other model",
    );
    assert!(message().contains("rc_world_set_params"), "{}", message());
    unchanged("after the refused restores");
    // SAFETY: valid pointers and sizes.
    unsafe {
        let mut q = RcParams::default();
        expect(
            rc_vehicle_snapshot_params(
                suv_car.as_ptr(),
                suv_car.len(),
                &mut q,
                size_of::<RcParams>(),
            ),
            RcStatus::Ok,
            "snapshot params",
        );
        assert_eq!(q, p);
        expect(
            rc_world_set_params(w, &q, size_of::<RcParams>()),
            RcStatus::Ok,
            "set",
        );
    }
    expect(restore(w, 1, &suv_car), RcStatus::Ok, "same model now");
    assert_eq!(save(w, 1), suv_car);
    for h in [w, other] {
        rc_world_destroy(h);
    }
}

/// splitmix64: a small fixed-seed generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len() as u64) as usize]
    }
    /// A number that is sometimes sensible and sometimes hostile.
    fn f64(&mut self) -> f64 {
        match self.below(8) {
            0 => f64::NAN,
            1 => self.pick(&[f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -f64::MAX]),
            2 => self.pick(&[0.0, -0.0, f64::MIN_POSITIVE, 1e-300, 1e300]),
            3 => f64::from_bits(self.next()),
            _ => (self.below(2_000_001) as f64 - 1_000_000.0) / 1000.0,
        }
    }
    fn dt(&mut self) -> f64 {
        if self.below(2) == 0 {
            self.pick(&[DT, 1.0 / 60.0, 0.05, 0.001])
        } else {
            self.f64()
        }
    }
}

fn cases() -> usize {
    std::env::var("ROLLCAGE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000)
}

#[test]
fn random_calls_with_hostile_arguments_return_codes_and_never_panic() {
    let _g = serial();
    let mut rng = Rng(0x5eed_0007);
    let mut live: Vec<RcWorld> = vec![create("demo"), create("flat")];
    let mut dead: Vec<RcWorld> = Vec::new();
    let scenes: [&[u8]; 6] = [b"demo", b"flat", b"hills", b"moon", b"\xff\xfe", b""];
    let mut state = RcVehicleState::default();

    let mut params_buf = [RcParams::default(); 2];
    let mut buf = vec![0.0f64; 6 * RC_POSE_DOUBLES + 1];
    let mut text = [0 as c_char; 512];
    let mut snap = vec![0u8; RC_VEHICLE_SNAPSHOT_BYTES];
    let (mut ok, mut refused) = (0usize, 0usize);
    let n = cases();
    for case in 0..n {
        let handle = match rng.below(10) {
            0..=5 => rng.pick(&live),
            6 | 7 if !dead.is_empty() => rng.pick(&dead),
            8 => 0,
            _ => rng.next() as u32,
        };
        let index = rng.pick(&[0u32, 1, 2, 5, 1000, u32::MAX]);
        let size_of_or = |rng: &mut Rng, right: usize| {
            if rng.below(4) == 0 {
                rng.pick(&[0, right - 1, right + 1, usize::MAX])
            } else {
                right
            }
        };
        let is_live = live.contains(&handle);

        let before = if is_live { Some(hash(handle)) } else { None };
        let op = rng.below(26);
        // SAFETY: every non-null pointer is valid for the size or length passed with it
        // (or for more); only the values and the sizes claimed are hostile.
        let status = unsafe {
            match op {
                0 => {
                    if live.len() >= 6 {
                        let old = live.pop().unwrap();
                        expect(rc_world_destroy(old), RcStatus::Ok, "destroy extra");
                        dead.push(old);
                    }
                    let s = rng.pick(&scenes);
                    let mut w = 0;
                    let ptr = if rng.below(8) == 0 {
                        std::ptr::null()
                    } else {
                        s.as_ptr().cast()
                    };
                    let st = rc_world_create(ptr, s.len(), &mut w);
                    if st == RcStatus::Ok {
                        live.push(w);
                    }
                    st
                }
                1 if live.len() > 2 || !is_live => {
                    let st = rc_world_destroy(handle);
                    if st == RcStatus::Ok {
                        live.retain(|&h| h != handle);
                        dead.push(handle);
                    }
                    st
                }
                2 => rc_world_set_vehicle_count(
                    handle,
                    rng.pick(&[0, 1, 3, 5, RC_MAX_VEHICLES + 1, u32::MAX]),
                ),
                3 => rc_vehicle_place(handle, index, rng.f64(), rng.f64(), rng.f64(), rng.f64()),
                4 => {
                    let c = RcControls {
                        throttle: rng.f64(),
                        brake: rng.f64(),
                        steer: rng.f64(),
                        handbrake: rng.f64(),
                        reverse: rng.f64(),
                    };
                    let size = size_of_or(&mut rng, size_of::<RcControls>());
                    rc_vehicle_set_controls(handle, index, &c, size)
                }
                5 => {
                    let size = size_of_or(&mut rng, size_of::<RcVehicleState>());
                    rc_vehicle_get_state(handle, index, &mut state, size)
                }
                6 => rc_world_step(handle, rng.dt(), rng.below(5) as u32),
                7 => {
                    let mut steps = 0;
                    rc_world_advance(handle, rng.f64(), &mut steps)
                }
                8 => {
                    let len = rng.below(buf.len() as u64) as usize;
                    let ptr = match rng.below(4) {
                        0 => std::ptr::null_mut(),
                        // One byte in: misaligned, and still inside the buffer.
                        1 => buf.as_mut_ptr().cast::<u8>().add(1).cast::<f64>(),
                        _ => buf.as_mut_ptr(),
                    };
                    rc_world_write_poses(handle, rng.f64(), ptr, len.min(buf.len() - 1))
                }
                9 => {
                    let mut p = RcParams::default();
                    let name = rng.pick(&["sedan", "suv", "buggy"]);
                    rc_params_preset(
                        name.as_ptr().cast(),
                        name.len(),
                        &mut p,
                        size_of::<RcParams>(),
                    );
                    // Break one field: a double (as raw bits of the struct) or an enum.
                    let doubles = 52;
                    let k = rng.below(doubles + 6) as usize;
                    let raw = (&mut p as *mut RcParams).cast::<u8>();
                    if k < doubles as usize {
                        raw.add(8 * k).cast::<f64>().write_unaligned(rng.f64());
                    } else {
                        raw.add(8 * doubles as usize + 4 * (k - doubles as usize))
                            .cast::<u32>()
                            .write_unaligned(rng.next() as u32 % 5);
                    }
                    params_buf[0] = p;
                    let size = size_of_or(&mut rng, size_of::<RcParams>());
                    if rng.below(2) == 0 {
                        rc_world_set_params(handle, &params_buf[0], size)
                    } else {
                        rc_params_validate(&params_buf[0], size)
                    }
                }
                10 => {
                    let size = size_of_or(&mut rng, size_of::<RcParams>());
                    rc_world_get_params(handle, &mut params_buf[1], size)
                }
                11 => {
                    let mut count = 0;
                    let len = rng.below(text.len() as u64 + 1) as usize;
                    let ptr = if rng.below(3) == 0 {
                        std::ptr::null_mut()
                    } else {
                        text.as_mut_ptr()
                    };
                    rc_world_stability_warnings(handle, rng.dt(), &mut count, ptr, len)
                }
                12 => {
                    let pts = rng.below(6) as u32;
                    let path: Vec<f64> = (0..2 * pts).map(|_| rng.f64()).collect();
                    rc_world_set_autopilot(
                        handle,
                        index,
                        rng.below(3) as u32,
                        path.as_ptr(),
                        pts,
                        rng.f64(),
                    )
                }
                13 => rc_world_set_fixed_step(handle, rng.dt()),
                14 => {
                    let len = rng.below(buf.len() as u64) as usize;
                    rc_world_terrain_heights(handle, buf.as_mut_ptr(), len)
                }
                16 => {
                    let len = rng.pick(&[0, 1, RC_VEHICLE_SNAPSHOT_BYTES - 1, snap.len()]);
                    let ptr = if rng.below(4) == 0 {
                        std::ptr::null_mut()
                    } else {
                        snap.as_mut_ptr()
                    };
                    let mut written = 0;
                    rc_vehicle_save(handle, index, ptr, len, &mut written)
                }
                17 => {
                    // What the last save wrote, changed or cut now and then.
                    let mut bytes = snap.clone();
                    match rng.below(4) {
                        0 => {
                            let i = rng.below(bytes.len() as u64) as usize;
                            bytes[i] ^= 1 << rng.below(8);
                        }
                        1 => bytes.truncate(rng.below(bytes.len() as u64) as usize),
                        _ => {}
                    }
                    rc_vehicle_restore(handle, index, bytes.as_ptr(), bytes.len())
                }
                18 => {
                    // A model from the world's own parameters with one number made hostile
                    // (a world at the model limit refuses it, too).
                    let mut p = RcParams::default();
                    rc_world_get_params(handle, &mut p, size_of::<RcParams>());
                    match rng.below(3) {
                        0 => p.mass = rng.f64(),
                        1 => p.wheel_radius = rng.f64(),
                        _ => {}
                    }
                    let size = size_of_or(&mut rng, size_of::<RcParams>());
                    let mut m = 0;
                    rc_world_add_model(handle, &p, size, &mut m)
                }
                19 => rc_vehicle_set_model(handle, index, rng.pick(&[0, 1, 2, 300, u32::MAX])),
                20 => rc_world_set_vehicle_contact(handle, rng.pick(&[0, 1, -1, i32::MIN])),
                21 => {
                    let mut points = 0;
                    let out = if rng.below(4) == 0 {
                        std::ptr::null_mut()
                    } else {
                        &mut points
                    };
                    rc_vehicle_contact_points(handle, index, out)
                }
                22 => {
                    // A friction map: accepted only on a world without vehicles or added
                    // models, with a sane grid and cells that index the palette.
                    let cell = rng.f64();
                    let map = RcSurfaceMap {
                        origin: [rng.f64(), rng.f64()],
                        cell_size: rng.pick(&[1.0, 0.5, cell]),
                        nx: rng.pick(&[0, 1, 3, 70_000]),
                        ny: rng.pick(&[0, 1, 2, u32::MAX]),
                        outside: rng.pick(&[0, 5, 6, 256]),
                    };
                    let n = (map.nx as usize).saturating_mul(map.ny as usize).min(9);
                    let cells: Vec<u8> = (0..n).map(|_| rng.pick(&[0, 5, 6, 255])).collect();
                    let size = rng.pick(&[size_of::<RcSurfaceMap>(), 8]);
                    rc_world_set_surface_map(
                        handle,
                        &map,
                        size,
                        cells.as_ptr(),
                        cells.len().saturating_sub(rng.below(2) as usize),
                        std::ptr::null(),
                        0,
                        0,
                    )
                }
                23 => rc_world_reserve_contact_pairs(
                    handle,
                    rng.pick(&[0, 1, 1000, RC_MAX_CONTACT_PAIRS + 1, u32::MAX]),
                ),
                24 => {
                    // The contact report: null or short buffers, wrong struct sizes.
                    let mut pairs = [RcVehicleContactPair::default(); 4];
                    let mut count = 0;
                    let count_ptr = if rng.below(4) == 0 {
                        std::ptr::null_mut()
                    } else {
                        &mut count
                    };
                    let out = if rng.below(3) == 0 {
                        std::ptr::null_mut()
                    } else {
                        pairs.as_mut_ptr()
                    };
                    let size = size_of_or(&mut rng, size_of::<RcVehicleContactPair>());
                    rc_world_vehicle_contact_pairs(
                        handle,
                        count_ptr,
                        out,
                        size,
                        rng.below(5) as usize,
                    )
                }
                _ => {
                    let mut h = 0;
                    // Past the end only: running a canonical run takes milliseconds.
                    rc_canonical_run_hash(rc_canonical_run_count() + index % 7, &mut h)
                }
            }
        };
        assert_ne!(
            status,
            RcStatus::Internal,
            "case {case}, op {op}: a panic reached the boundary: {}",
            message()
        );
        if status == RcStatus::Ok {
            ok += 1;
        } else {
            refused += 1;
            assert!(!message().is_empty(), "case {case}, op {op}: no message");
            if let Some(h) = before {
                if live.contains(&handle) {
                    let m = message();
                    assert_eq!(
                        hash(handle),
                        h,
                        "case {case}, op {op}: a failed call ({status:?}: {m}) changed the world"
                    );
                }
            }
        }
        // The states of live worlds stay finite whatever was thrown at them.
        if is_live && live.contains(&handle) {
            let mut count = 0;
            // SAFETY: valid out pointers.
            unsafe { rc_world_vehicle_count(handle, &mut count) };
            for i in 0..count {
                // SAFETY: valid out pointer.
                unsafe {
                    rc_vehicle_get_state(handle, i, &mut state, size_of::<RcVehicleState>());
                }
                let pose = state.position.iter().chain(&state.rotation);
                let motion = state.velocity.iter().chain(&state.angular_velocity);
                if !pose.chain(motion).all(|v| v.is_finite()) {
                    let mut p = RcParams::default();
                    // SAFETY: valid out pointer.
                    unsafe { rc_world_get_params(handle, &mut p, size_of::<RcParams>()) };
                    panic!(
                        "case {case}, op {op}: vehicle {i} is not finite: {state:?}\nparams {p:?}"
                    );
                }
            }
        }
    }
    for w in live {
        rc_world_destroy(w);
    }
    // Both kinds of outcome happened often: the test exercised the checks and the work.
    assert!(
        ok > n / 10 && refused > n / 10,
        "ok {ok}, refused {refused}"
    );
    eprintln!("{n} random C ABI calls: {ok} succeeded, {refused} refused with a code");
}

/// A name whose length counts its terminator (`rc_world_create("demo", sizeof "demo")`,
/// the usual C slip) is refused as an invalid argument whose message says so; it was
/// `RC_STATUS_UNKNOWN_NAME` with "no scene `demo` (scenes: ..., demo, ...)", the NUL
/// invisible in the message.
#[test]
fn a_name_length_that_counts_the_terminator_is_refused_saying_so() {
    let _g = serial();
    let mut w = 0;
    let mut p = RcParams::from_params(&rollcage::VehicleParams::sedan());
    // SAFETY: the pointers are valid for the lengths given (the NUL included).
    unsafe {
        expect(
            rc_world_create(c"demo".as_ptr(), 5, &mut w),
            RcStatus::InvalidArgument,
            "scene with its NUL",
        );
        assert!(
            message().contains("NUL byte at index 4") && message().contains("strlen"),
            "{}",
            message()
        );
        expect(
            rc_params_preset(c"suv".as_ptr(), 4, &mut p, size_of::<RcParams>()),
            RcStatus::InvalidArgument,
            "preset with its NUL",
        );
        assert!(message().contains("NUL"), "{}", message());
        ok(
            rc_world_create(c"demo".as_ptr(), 4, &mut w),
            "scene without it",
        );
    }
    ok(rc_world_destroy(w), "destroy");
}
