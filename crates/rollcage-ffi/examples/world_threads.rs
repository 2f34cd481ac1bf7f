//! Thread scaling of a C ABI world: 1024 cars on the demo scene, `rc_world_step(w, 1/240,
//! 4)` per frame, every car on autopilot (or, with `manual`, on fixed controls). Two
//! worlds with the same cars, one on 1 thread and one on 2, are stepped in alternating
//! blocks of 20 frames (their states stay bit-identical: the printed hashes match); the
//! scaling is the median over 41 block pairs of the ratio of the two blocks' times.
//! `cargo run --release -p rollcage-ffi --example world_threads [-- manual]`.

use rollcage_ffi::*;

/// Mirror of `loopPath` in viewer/src/fleet.ts.
fn loop_path([x0, y0, x1, y1]: [f64; 4]) -> Vec<f64> {
    let c = [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]];
    let mut out = Vec::new();
    for s in 0..4 {
        let ([x0, y0], [x1, y1]) = (c[s], c[s + 1]);
        let len = (x1 - x0).abs() + (y1 - y0).abs();
        let mut d = 0.0;
        while d < len {
            let sign = |v: f64| {
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            };
            out.push(x0 + sign(x1 - x0) * d);
            out.push(y0 + sign(y1 - y0) * d);
            d += 2.0;
        }
    }
    out
}

fn ok(s: RcStatus) {
    assert_eq!(s, RcStatus::Ok);
}

/// Mirror of `spawnFleet`.
fn spawn_fleet(w: RcWorld, n: u32) {
    ok(rc_world_set_vehicle_count(w, n));
    let loops = [
        [-110.0, -112.0, 45.0, -2.0],
        [-95.0, -95.0, 35.0, -40.0],
        [25.0, 25.0, 110.0, 110.0],
    ];
    let per_loop = (n - 1).div_ceil(loops.len() as u32);
    let mut car = 1;
    for h in loops {
        let path = loop_path(h);
        let pts = path.len() / 2;
        let first = car;
        let mut k = 0;
        while k < per_loop && car < n {
            let p = (k as usize * pts) / per_loop as usize;
            let q = (p + 1) % pts;
            let yaw = (path[2 * q + 1] - path[2 * p + 1]).atan2(path[2 * q] - path[2 * p]);
            ok(rc_vehicle_place(
                w,
                car,
                path[2 * p],
                path[2 * p + 1],
                yaw,
                0.0,
            ));
            k += 1;
            car += 1;
        }
        if car > first {
            ok(unsafe {
                rc_world_set_autopilot(w, first, car - first, path.as_ptr(), pts as u32, 12.0)
            });
        }
    }
}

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
