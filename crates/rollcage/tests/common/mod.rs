//! Helpers shared by the behaviour tests.
#![allow(dead_code)]

use rollcage::{Controls, Surface, Terrain, Vehicle, VehicleParams};

/// Places `car` at a random spot within `half` metres of the origin where its body is
/// clear of the ground (not half inside a ramp), facing a random way, lifted 0-`lift` m.
pub fn place_clear(car: &mut Vehicle, terrain: &Terrain, rng: &mut Rng, half: f64, lift: f64) {
    loop {
        let (x, y) = (rng.range(-half, half), rng.range(-half, half));
        car.place_on_ground(terrain, x, y, rng.range(-3.0, 3.0), rng.range(0.0, lift));
        let s = car.state;
        let clear = car.model().chassis_points_b().iter().all(|c| {
            terrain
                .penetration(s.position_w + s.rotation_wb.rotate(*c))
                .is_none()
        });
        if clear {
            return;
        }
    }
}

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

/// A small deterministic random generator (xorshift64*), so tests need no dependency.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}
