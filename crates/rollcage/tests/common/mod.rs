//! Helpers shared by the behaviour tests.
#![allow(dead_code)]

use rollcage::{Controls, Surface, Terrain, Vehicle, VehicleParams};

/// The step most tests use (s).
pub const DT: f64 = 1.0 / 240.0;

/// A car of `params` at rest on `terrain` at (x, y) facing `yaw`, settled for `settle`
/// seconds with no input.
pub fn settled(
    params: VehicleParams,
    terrain: &Terrain,
    x: f64,
    y: f64,
    yaw: f64,
    settle: f64,
) -> Vehicle {
    let mut car = Vehicle::new(params).expect("valid params");
    car.place_on_ground(terrain, x, y, yaw, 0.0);
    car.step_n(terrain, DT, (settle / DT) as u32)
        .expect("valid step");
    car
}

/// Flat ground of one friction coefficient.
pub fn flat_with_friction(friction: f64) -> Terrain {
    Terrain::flat().with_surface(Surface {
        name: "test",
        friction,
    })
}

/// Runs `seconds` of simulation with fixed controls.
pub fn hold(car: &mut Vehicle, terrain: &Terrain, controls: Controls, seconds: f64) {
    car.set_controls(controls).expect("finite controls");
    car.step_n(terrain, DT, (seconds / DT).round() as u32)
        .expect("valid step");
}
