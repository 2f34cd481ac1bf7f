//! Times the batch on the benchmark hills: N cars, dt 1/240, one thread.
use rollcage::{scenes, Controls, Vehicle, VehicleParams};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(256);
    let steps: u32 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(240);
    let terrain = scenes::bench_hills();
    let mut cars: Vec<Vehicle> = (0..n)
        .map(|i| {
            let mut c = Vehicle::new(VehicleParams::sedan()).unwrap();
            let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
            c.place_on_ground(&terrain, x, y, yaw, 0.0);
            c
        })
        .collect();
    for (i, c) in cars.iter_mut().enumerate() {
        c.set_controls(scenes::bench_fleet_controls(i, 0.0))
            .unwrap();
        c.step_n(&terrain, 1.0 / 240.0, 240).unwrap();
    }
    let t0 = std::time::Instant::now();
    for c in cars.iter_mut() {
        c.step_n(&terrain, 1.0 / 240.0, steps).unwrap();
    }
    let el = t0.elapsed().as_secs_f64();
    let _ = Controls::default();
    println!(
        "{:.1} ns per vehicle-step ({} cars x {} steps)",
        el * 1e9 / (n as f64 * steps as f64),
        n,
        steps
    );
}
