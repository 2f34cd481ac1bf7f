//! Random driving on random rough terrain: the simulation never produces NaN and never
//! lets the car fall through the ground.

mod common;
use common::*;
use rollcage::{Controls, Heightfield, Surface, Terrain, Vehicle, VehicleParams};

/// Rough terrain: 1 m cells with +-0.25 m of noise on +-3 m hills, and a few ramps.
fn rough_terrain(rng: &mut Rng) -> Terrain {
    let n = 121;
    let mut heights = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 - 60.0, j as f64 - 60.0);
            heights.push(3.0 * (0.11 * x).sin() * (0.07 * y).cos() + rng.range(-0.25, 0.25));
        }
    }
    let hf = Heightfield::new(n, n, 1.0, [-60.0, -60.0], heights).unwrap();
    let mut t = Terrain::heightfield(hf);
    for k in 0..4 {
        let (x, y, heading) = (
            -30.0 + 20.0 * k as f64,
            rng.range(-30.0, 30.0),
            rng.range(-3.0, 3.0),
        );
        let ramp = ramp_on_ground(&t, x, y, heading, 8.0, 4.0, 2.5, 0.3, Surface::GRAVEL);
        t.add_primitive(ramp);
    }
    t
}

#[test]
fn random_controls_on_rough_terrain_never_give_nan_or_fall_through_the_ground() {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let terrain = rough_terrain(&mut rng);
    let presets = [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ];
    let mut steps = 0u64;
    for run in 0..30 {
        let mut car = Vehicle::new(presets[run % 3].clone()).unwrap();
        place_clear(&mut car, &terrain, &mut rng, 30.0, 2.0);
        let dt = [1.0 / 60.0, 1.0 / 120.0, 1.0 / 240.0][run % 3];
        for k in 0..(20.0 / dt) as usize {
            if k % 30 == 0 {
                let controls = Controls {
                    throttle: rng.range(-0.5, 1.5),
                    brake: rng.range(-1.0, 1.0),
                    steer: rng.range(-1.5, 1.5),
                    handbrake: rng.range(-3.0, 1.0),
                    reverse: rng.next_f64() < 0.2,
                };
                car.set_controls(controls).unwrap();
            }
            car.step(&terrain, dt).unwrap();
            steps += 1;
            let s = &car.state;
            assert!(s.is_finite(), "run {run} step {k}: non-finite state {s:?}");
            let p = s.position_w;
            if p.x.abs() > 59.0 || p.y.abs() > 59.0 {
                break; // drove off the edge of the grid, where there is no ground
            }
            // No tunnelling: no chassis point deeper than 0.25 m inside the terrain.
            for c in car.model().chassis_points_b() {
                let q = p + s.rotation_wb.rotate(*c);
                if let Some(pen) = terrain.penetration(q) {
                    assert!(
                        pen.depth < 0.25,
                        "run {run} step {k}: chassis point {:.3} m deep",
                        pen.depth
                    );
                }
            }
            assert!(s.speed() < 100.0, "run {run} step {k}: speed {}", s.speed());
        }
    }
    // 30 runs of 20 s at 60, 120 and 240 Hz are 84 000 steps; most stay on the grid.
    assert!(steps > 60_000, "enough steps exercised: {steps}");
}
