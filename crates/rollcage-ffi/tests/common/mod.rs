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
