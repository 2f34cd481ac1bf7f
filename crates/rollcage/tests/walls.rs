//! A car driven into a wall (a terrain primitive) stops on the side it came from.

use rollcage::{Primitive, Quat, Surface, Terrain, Vec3, Vehicle, VehicleParams};

/// Drives the sedan at `v0` (m/s) into a 1.5 m high wall `thickness` metres thick whose
/// near face is at x = 20 - thickness / 2, for 2 s at step `dt`. Returns how far the
/// front of the chassis ever got past the near face, the rearmost chassis point's x
/// and the forward velocity at the end.
fn into_wall(thickness: f64, v0: f64, dt: f64) -> (f64, f64, f64) {
    let wall = Primitive::cuboid(
        Vec3::new(20.0, 0.0, 0.75),
        Vec3::new(0.5 * thickness, 5.0, 0.75),
        Quat::IDENTITY,
        Surface::ASPHALT,
    )
    .unwrap();
    let terrain = Terrain::flat().with_primitive(wall);
    let face = 20.0 - 0.5 * thickness;
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 10.0, 0.0, 0.0, 0.0);
    car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
    let xs = |car: &Vehicle| {
        let s = car.state;
        car.model()
            .chassis_points_b()
            .map(|p| (s.position_w + s.rotation_wb.rotate(p)).x)
    };
    let mut past = f64::MIN;
    for _ in 0..(2.0 / dt) as u32 {
        car.step(&terrain, dt).unwrap();
        past = past.max(xs(&car).into_iter().fold(f64::MIN, f64::max) - face);
    }
    let rear = xs(&car).into_iter().fold(f64::MAX, f64::min);
    (past, rear, car.state.velocity_w.x)
}

#[test]
fn a_car_driven_into_a_wall_thicker_than_two_steps_of_travel_stops_on_its_near_side() {
    // (thickness m, speed m/s, step s), each wall at least 2 v0 dt thick. Before the
    // chassis points were pushed out of a primitive on their body's side, a point past
    // the middle of the wall went out through the far face: every one of these ended
    // with the wall inside the car (the front 1.0-2.4 m past the near face).
    for (thickness, v0, dt) in [
        (0.2, 20.0, 1.0 / 240.0),
        (0.4, 45.0, 1.0 / 240.0),
        (0.6, 30.0, 1.0 / 120.0),
        (1.0, 30.0, 1.0 / 60.0),
        (1.0, 45.0, 1.0 / 120.0),
    ] {
        assert!(thickness >= 2.0 * v0 * dt);
        let (past, rear, vx) = into_wall(thickness, v0, dt);
        let at = format!("{thickness} m wall at {v0} m/s, dt 1/{:.0}", 1.0 / dt);
        // A point moves v0 dt into the wall before the contact sees it, and the stop,
        // shared by the touching points, lets the body go on by less than as much again:
        // under 2 v0 dt, which is inside the wall.
        assert!(past < 2.0 * v0 * dt, "{at}: the front got {past:.3} m in");
        // It ends on the near side (the whole body before the near face), stopped or
        // thrown back, never faster than it came (the contact only takes energy out
        // apart from its spring's).
        assert!(
            rear < 20.0 - 0.5 * thickness,
            "{at}: the rear of the car is at x = {rear:.2}, past the wall's near face"
        );
        assert!(vx <= 1e-9 && -vx < v0, "{at}: ends at {vx:.2} m/s");
    }
}
