//! Helpers shared by the C ABI tests (each test binary uses part of them).
#![allow(dead_code)]

use std::ffi::CStr;
use std::sync::Mutex;

use rollcage_ffi::*;

/// The world table is process-wide: the tests of one binary take turns.
static SERIAL: Mutex<()> = Mutex::new(());

pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// The message of the last failed call on this thread.
pub fn message() -> String {
    // SAFETY: rc_last_error_message never returns null and is NUL-terminated.
    unsafe { CStr::from_ptr(rc_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

/// Checks that `got` is `want` and that a failure carries a message.
#[track_caller]
pub fn expect(got: RcStatus, want: RcStatus, what: &str) {
    assert_eq!(got, want, "{what}: {}", message());
    if want != RcStatus::Ok {
        assert!(!message().is_empty(), "{what}: no message");
    }
}

/// Checks that a call succeeded.
#[track_caller]
pub fn ok(got: RcStatus, what: &str) {
    expect(got, RcStatus::Ok, what);
}

/// A world on built-in scene `scene`.
pub fn create(scene: &str) -> RcWorld {
    let mut w = 0;
    // SAFETY: valid string and out pointer.
    let s = unsafe { rc_world_create(scene.as_ptr().cast(), scene.len(), &mut w) };
    ok(s, "create");
    w
}

/// A small fixed-seed generator (xorshift64*), so a failure reproduces.
pub struct Rng(pub u64, pub bool);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Values in [-a, a]; while `self.1` (a hostile case) sometimes NaN, infinite, huge
    /// or zero.
    pub fn value(&mut self, a: f64) -> f64 {
        if !self.1 {
            return (2.0 * self.unit() - 1.0) * a;
        }
        match self.below(12) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1e300,
            3 => 0.0,
            _ => (2.0 * self.unit() - 1.0) * a,
        }
    }
}

/// Drives one car for 1 s at full throttle and some steer from (x, y) on `world`, a
/// terrain a fuzz case made: placing may be refused (no ground there), stepping never
/// fails, and the state stays finite. Destroys the world.
pub fn drive_on_and_destroy(world: RcWorld, x: f64, y: f64, steer: f64, case: &str) {
    ok(rc_world_set_vehicle_count(world, 1), "count");
    let placed = rc_vehicle_place(world, 0, x, y, 0.2, 0.0);
    assert!(
        matches!(placed, RcStatus::Ok | RcStatus::InvalidArgument),
        "{case}: place gave {placed:?}: {}",
        message()
    );
    let c = RcControls {
        throttle: 1.0,
        steer,
        ..Default::default()
    };
    // SAFETY: valid struct and size.
    ok(
        unsafe { rc_vehicle_set_controls(world, 0, &c, std::mem::size_of::<RcControls>()) },
        "controls",
    );
    ok(rc_world_step(world, 1.0 / 240.0, 240), "step");
    let mut st = RcVehicleState::default();
    // SAFETY: valid struct and size.
    ok(
        unsafe { rc_vehicle_get_state(world, 0, &mut st, std::mem::size_of::<RcVehicleState>()) },
        "state",
    );
    assert!(
        st.position
            .iter()
            .chain(&st.velocity)
            .all(|v| v.is_finite()),
        "{case}: state {st:?}"
    );
    ok(rc_world_destroy(world), "destroy");
}

/// Cases of a C ABI fuzz test: 300, or `ROLLCAGE_FUZZ_CASES / 50` when that is more
/// (`make fuzz` sets it).
pub fn fuzz_cases() -> usize {
    std::env::var("ROLLCAGE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .map_or(300, |n| (n / 50).max(300))
}
