//! Helpers shared by the behaviour tests.
#![allow(dead_code)]

use rollcage::terrain::append_box;
use rollcage::{Controls, Surface, Terrain, TriangleMesh, Vec3, Vehicle, VehicleParams};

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
    Terrain::flat()
        .with_surface(Surface {
            name: "test",
            friction,
        })
        .expect("Kf in [0, 1]")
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

/// The lowest ground height (m) under the world rectangle centred at (x, y), `half_x` by
/// `half_y` metres either side, rotated by `heading` (sampled on a 9 x 9 grid plus the
/// heightfield's cell size keeps the error under the terrain's slope times a cell).
pub fn lowest_ground(
    terrain: &Terrain,
    x: f64,
    y: f64,
    heading: f64,
    half_x: f64,
    half_y: f64,
) -> f64 {
    let (c, s) = (heading.cos(), heading.sin());
    let mut low = f64::INFINITY;
    for a in 0..9 {
        for b in 0..9 {
            let u = (a as f64 / 4.0 - 1.0) * half_x;
            let v = (b as f64 / 4.0 - 1.0) * half_y;
            if let Some(h) = terrain.height_at(x + c * u - s * v, y + s * u + c * v) {
                low = low.min(h);
            }
        }
    }
    low
}

/// A ramp standing on the ground (its base sunk `sink` metres below the lowest ground
/// under it), so it has no overhang: primitives are solid from above and the sides only.
#[allow(clippy::too_many_arguments)]
pub fn ramp_on_ground(
    terrain: &Terrain,
    x: f64,
    y: f64,
    heading: f64,
    length: f64,
    width: f64,
    height: f64,
    sink: f64,
    surface: Surface,
) -> rollcage::Primitive {
    let (c, s) = (heading.cos(), heading.sin());
    let mid = (x + c * 0.5 * length, y + s * 0.5 * length);
    // Grow the footprint by a metre so the sampling grid's gaps cannot hide a dip.
    let low = lowest_ground(
        terrain,
        mid.0,
        mid.1,
        heading,
        0.5 * length + 1.0,
        0.5 * width + 1.0,
    );
    let base = low - sink;
    let start_ground = terrain.height_at(x, y).unwrap_or(low);
    rollcage::Primitive::ramp(
        rollcage::Vec3::new(x, y, base),
        heading,
        length,
        width,
        height + (start_ground - base),
        surface,
    )
    .expect("valid ramp")
}

/// A triangle-mesh ground: flat at z = 0 over [-60, 60]^2 (two triangles facing up),
/// and a closed box for each (lower corner, upper corner) of `boxes` (m, world).
pub fn mesh_ground_and(boxes: &[(Vec3, Vec3)]) -> Terrain {
    let s = 60.0;
    let mut v = vec![
        Vec3::new(-s, -s, 0.0),
        Vec3::new(s, -s, 0.0),
        Vec3::new(s, s, 0.0),
        Vec3::new(-s, s, 0.0),
    ];
    let mut t = vec![[0, 1, 2], [0, 2, 3]];
    for &(lo, hi) in boxes {
        append_box(&mut v, &mut t, lo, hi);
    }
    Terrain::mesh(TriangleMesh::new(v, t).expect("a valid mesh"))
}
