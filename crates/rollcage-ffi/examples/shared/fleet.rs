//! The viewer's fleet (viewer/src/fleet.ts) through the C ABI, shared by the examples
//! that time it (`#[path]`-included, so it is not an example of its own).

use rollcage_ffi::*;

/// Mirror of `loopPath` in viewer/src/fleet.ts.
pub fn loop_path([x0, y0, x1, y1]: [f64; 4]) -> Vec<f64> {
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

pub fn ok(s: RcStatus) {
    assert_eq!(s, RcStatus::Ok);
}

/// Mirror of `spawnFleet`.
pub fn spawn_fleet(w: RcWorld, n: u32) {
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
