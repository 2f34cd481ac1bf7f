//! Thread scaling of a C ABI world: 1024 cars on the demo scene, `rc_world_step(w, 1/240,
//! 4)` per frame, every car on autopilot (or, with `manual`, on fixed controls). Two
//! worlds with the same cars, one on 1 thread and one on 2, are stepped in alternating
//! blocks of 20 frames (their states stay bit-identical: the printed hashes match); the
//! scaling is the median over 41 block pairs of the ratio of the two blocks' times.
//! `cargo run --release -p rollcage-ffi --example world_threads [-- manual]`.

use rollcage_ffi::*;

#[path = "shared/fleet.rs"]
mod fleet;
use fleet::{ok, spawn_fleet};

fn world(threads: u32, cars: u32, manual: bool) -> RcWorld {
    let mut w: RcWorld = 0;
    ok(unsafe { rc_world_create(c"demo".as_ptr(), 4, &mut w) });
    ok(rc_world_set_threads(w, threads));
    spawn_fleet(w, cars);
    if manual {
        let c = RcControls {
            throttle: 0.4,
            brake: 0.0,
            steer: 0.2,
            handbrake: 0.0,
            reverse: 0.0,
        };
        for i in 0..cars {
            ok(unsafe { rc_vehicle_set_controls(w, i, &c, core::mem::size_of::<RcControls>()) });
        }
    }
    w
}

fn main() {
    const CARS: u32 = 1024;
    const DT: f64 = 1.0 / 240.0;
    let manual = std::env::args().nth(1).is_some_and(|a| a == "manual");
    let (one, two) = (world(1, CARS, manual), world(2, CARS, manual));
    let block = |w: RcWorld| {
        let t0 = std::time::Instant::now();
        for _ in 0..20 {
            ok(rc_world_step(w, DT, 4));
        }
        t0.elapsed().as_secs_f64()
    };
    let mut ratio: Vec<f64> = (0..41).map(|_| block(one) / block(two)).collect();
    ratio.sort_by(f64::total_cmp);
    let (mut h1, mut h2) = (0u64, 0u64);
    ok(unsafe { rc_world_state_hash(one, &mut h1) });
    ok(unsafe { rc_world_state_hash(two, &mut h2) });
    assert_eq!(h1, h2, "one and two threads must give the same bits");
    println!(
        "{CARS} cars, {}: 2 threads / 1 thread {:.2}x [{:.2}-{:.2}] over 41 block pairs, hash {h1:016x}",
        if manual { "fixed controls" } else { "on autopilot" },
        ratio[20],
        ratio[0],
        ratio[40]
    );
    ok(rc_world_destroy(one));
    ok(rc_world_destroy(two));
}
