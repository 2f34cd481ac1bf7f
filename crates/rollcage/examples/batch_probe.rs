//! Times a batch on the benchmark hills on one thread, for instruction counts under
//! callgrind (run it with `CALLS` and with 0, and subtract the set-up):
//! `batch_probe N STEPS_PER_CALL CALLS [compact|whole] [THREADS] [contact|alone] [mesh|hills] [bars]` steps N cars `CALLS`
//! times by `STEPS_PER_CALL` steps of 1/240 s after one second of warm-up, with the
//! controls set once; `compact` drops the wheels' world vectors
//! (`Batch::set_keep_wheel_vectors(false)`); `THREADS` (default 1) is `Batch::set_threads`;
//! `contact` turns vehicle contact on after the warm-up (the benchmark's cars are spread
//! over the hills, so this counts the broad phase, not collisions); `mesh` drives on the
//! same hills as a triangle mesh (`TriangleMesh::from_heightfield`); `bars` gives the sedan
//! anti-roll bars (20 000 N/m front, 10 000 N/m rear). It ends by printing
//! a hash of every car's final state, so a change can be checked bit for bit.
use std::sync::Arc;

use rollcage::{scenes, Batch, VehicleModel, VehicleParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: u32| args.get(i).map_or(default, |s| s.parse().unwrap());
    let (n, per_call, calls) = (arg(1, 256) as usize, arg(2, 1), arg(3, 240));
    let compact = args.get(4).is_some_and(|s| s == "compact");
    let threads = args.get(5).map_or(1, |s| s.parse().unwrap());
    let hills = scenes::bench_hills();
    let terrain = match (args.get(7).map(String::as_str), hills.ground()) {
        (Some("mesh"), rollcage::Ground::Heightfield(hf)) => rollcage::Terrain::mesh(
            rollcage::TriangleMesh::from_heightfield(hf).expect("the hills mesh"),
        ),
        _ => hills,
    };
    let mut b = Batch::new(Arc::new(terrain));
    b.set_threads(threads).unwrap();
    b.set_keep_wheel_vectors(!compact);
    let mut params = VehicleParams::sedan();
    if args.get(8).is_some_and(|s| s == "bars") {
        params.anti_roll_stiffness_front = 20_000.0;
        params.anti_roll_stiffness_rear = 10_000.0;
    }
    let m = b.add_model(VehicleModel::new(params).unwrap()).unwrap();
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        let id = b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
        b.set_controls(id, scenes::bench_fleet_controls(i, 0.0))
            .unwrap();
    }
    b.step(1.0 / 240.0, 240).unwrap();
    let contact = args.get(6).is_some_and(|s| s == "contact");
    b.set_vehicle_contact(contact);
    let t0 = std::time::Instant::now();
    for _ in 0..calls {
        b.step(1.0 / 240.0, per_call).unwrap();
    }
    let ns = t0.elapsed().as_secs_f64() * 1e9 / (n as f64 * f64::from(per_call * calls));
    let mut hash = rollcage::state::StateHasher::default();
    for row in 0..b.len() {
        hash.u64(b.state_at(row).bit_hash());
    }
    println!("final states' hash {:016x}", hash.finish());
    println!("{ns:.1} ns per vehicle-step ({n} cars, {per_call} steps x {calls} calls, compact {compact}, {threads} threads, contact {contact}, terrain {:?})", args.get(7));
}
