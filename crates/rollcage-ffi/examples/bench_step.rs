//! Native step cost per vehicle through the C ABI, the same work as
//! viewer/test/bench.ts does in wasm (200 cars on the demo scene on three loops; compare
//! the printed hashes): `cargo run --release -p rollcage-ffi --example bench_step`.

use rollcage_ffi::*;

#[path = "shared/fleet.rs"]
mod fleet;
use fleet::{ok, spawn_fleet};

fn main() {
    const CARS: u32 = 200;
    const WARM: u32 = 240;
    const STEPS: u32 = 1200;
    const DT: f64 = 1.0 / 240.0;
    let mut runs = Vec::new();
    let mut hash = 0u64;
    for _ in 0..5 {
        let mut w: RcWorld = 0;
        ok(unsafe { rc_world_create(c"demo".as_ptr(), 4, &mut w) });
        spawn_fleet(w, CARS);
        ok(rc_world_step(w, DT, WARM));
        let t0 = std::time::Instant::now();
        ok(rc_world_step(w, DT, STEPS));
        runs.push(t0.elapsed().as_secs_f64() * 1e9 / (CARS * STEPS) as f64);
        ok(unsafe { rc_world_state_hash(w, &mut hash) });
        ok(rc_world_destroy(w));
    }
    runs.sort_by(f64::total_cmp);
    println!(
        "native: {:.0} ns per vehicle-step (median of 5; {CARS} cars x {STEPS} steps on demo), hash {hash:016x}",
        runs[2]
    );
}
