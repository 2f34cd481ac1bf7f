//! A car driven into a wall (a terrain primitive, or a closed box of a triangle-mesh
//! ground) stops on the side it came from.

mod common;
use common::mesh_ground_and;
use rollcage::{Primitive, Quat, Surface, Terrain, Vec3, Vehicle, VehicleParams};

/// Flat ground at z = 0 and a box from `centre - half` to `centre + half` (m): a
/// primitive on a plane, or (`mesh`) a closed box on a mesh floor ([`mesh_ground_and`]).
fn flat_with_box(centre: Vec3, half: Vec3, mesh: bool) -> Terrain {
    if mesh {
        return mesh_ground_and(&[(centre - half, centre + half)]);
    }
    let b = Primitive::cuboid(centre, half, Quat::IDENTITY, Surface::ASPHALT).unwrap();
    Terrain::flat().with_primitive(b)
}

/// Drives the sedan at `v0` (m/s), heading `yaw` (rad from +x), from (10, 0) into a
/// 1.5 m high, 40 m long wall `thickness` metres thick whose near face is at
/// x = 20 - thickness / 2 (a primitive, or a closed box of a mesh ground: `mesh`), for
/// 2 s at step `dt`. Returns how far the front of the chassis ever got past the near
/// face, the rearmost chassis point's x and the velocity along x at the end.
fn into_wall(thickness: f64, v0: f64, yaw: f64, dt: f64, mesh: bool) -> (f64, f64, f64) {
    let terrain = flat_with_box(
        Vec3::new(20.0, 0.0, 0.75),
        Vec3::new(0.5 * thickness, 20.0, 0.75),
        mesh,
    );
    let face = 20.0 - 0.5 * thickness;
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 10.0, 0.0, yaw, 0.0);
    car.state.velocity_w = Vec3::new(v0 * yaw.cos(), v0 * yaw.sin(), 0.0);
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
        let (past, rear, vx) = into_wall(thickness, v0, 0.0, dt, false);
        let at = format!("{thickness} m wall at {v0} m/s, dt 1/{:.0}", 1.0 / dt);
        // A point moves v0 dt into the wall before the contact sees it, and the stop,
        // shared by the touching points, lets the body go on by less than as much again:
        // under 2 v0 dt, which is inside the wall.
        assert!(past < 2.0 * v0 * dt, "{at}: the front got {past:.3} m in");
        ends_on_near_side(&at, thickness, v0, rear, vx);
    }
}

/// It ends on the near side (the whole body before the near face), stopped or thrown
/// back, never faster than it came (the contact only takes energy out apart from its
/// spring's). "Stopped" allows 1e-6 m/s: a car that comes to rest against the wall is
/// still settling on its springs after 2 s (3e-9 m/s, 2e-18 by 10 s).
fn ends_on_near_side(at: &str, thickness: f64, v0: f64, rear: f64, vx: f64) {
    assert!(
        rear < 20.0 - 0.5 * thickness,
        "{at}: the rear of the car is at x = {rear:.2}, past the wall's near face"
    );
    assert!(vx <= 1e-6 && -vx < v0, "{at}: ends at {vx:e} m/s");
}

#[test]
fn a_car_driven_into_a_wall_thinner_than_one_step_of_travel_does_not_pass_through_it() {
    // (thickness m, speed m/s, heading rad, step s): walls of a tenth to a thirtieth of
    // the step's travel `v0 dt`, head-on and at 30 degrees, as a primitive and as a
    // closed box of a triangle-mesh ground. Each chassis point is swept along its path
    // within the step and arrives at the face it would enter; before that, every one of
    // these cars ended 30-80 m beyond the wall (a primitive's), or beyond the mesh's.
    for mesh in [false, true] {
        for (thickness, v0, yaw, dt) in [
            (0.05, 20.0, 0.0f64, 1.0 / 60.0),
            (0.05, 45.0, 0.0, 1.0 / 30.0),
            (0.1, 30.0, 0.0, 1.0 / 60.0),
            (0.05, 30.0, core::f64::consts::FRAC_PI_6, 1.0 / 60.0),
            (0.2, 45.0, 0.0, 1.0 / 60.0),
        ] {
            assert!(thickness < v0 * yaw.cos() * dt);
            let (past, rear, vx) = into_wall(thickness, v0, yaw, dt, mesh);
            let at = format!(
                "{thickness} m wall (mesh {mesh}) at {v0} m/s, heading {yaw:.3} rad, dt 1/{:.0}",
                1.0 / dt
            );
            // The sweep is linear in the step: what is left is the body's turn within
            // the step (second order in dt) and the contact spring's give at rest, 1 cm.
            assert!(past < 0.01, "{at}: the front got {past:.4} m in");
            ends_on_near_side(&at, thickness, v0, rear, vx);
        }
    }
}

/// Coasts the sedan at 20 m/s from x = 0 over a box on flat ground whose top is 1 cm
/// above the chassis's underside at ride height (0.150 m): `lengthwise`, a 20 m strip
/// 0.6 m wide between the wheels from x = 10; else a kerb across the road, 0.3 m deep at
/// x = 10 (a primitive, or a closed box of a mesh ground: `mesh`). Returns the lowest
/// forward speed over the 1.5 s after the front reaches it.
fn over_low_box(lengthwise: bool, dt: f64, mesh: bool) -> f64 {
    let (center, half) = if lengthwise {
        (Vec3::new(20.0, 0.0, 0.08), Vec3::new(10.0, 0.3, 0.08))
    } else {
        (Vec3::new(10.15, 0.0, 0.08), Vec3::new(0.15, 5.0, 0.08))
    };
    let terrain = flat_with_box(center, half, mesh);
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    car.state.velocity_w = Vec3::new(20.0, 0.0, 0.0);
    // The front of the chassis is 2.44 m ahead of the centre of mass: it reaches the box
    // at x = 10 after about (10 - 2.44) / 20 s.
    let reach = (10.0 - 2.44) / 20.0;
    let mut lowest = f64::MAX;
    for k in 0..((reach + 1.5) / dt) as u32 {
        car.step(&terrain, dt).unwrap();
        if k as f64 * dt > reach {
            lowest = lowest.min(car.state.velocity_w.x);
        }
    }
    lowest
}

#[test]
fn a_chassis_edge_grazing_the_top_of_a_low_box_rides_over_it_and_is_not_stopped() {
    // The sweep of a chassis point takes the face it would be pushed out through where
    // it is caught, so an edge that clips a box's side 1 cm under its top is lifted out
    // through the top, as a point caught inside always was (measured: 19.3 m/s along
    // the strip, 19.6 over the kerb, as before the sweep). Taking the face it entered
    // by instead slowed the car on the strip to 4.6 m/s at 1/60 s.
    for (lengthwise, mesh) in [(true, false), (false, false), (true, true), (false, true)] {
        for dt in [1.0 / 60.0, 1.0 / 240.0] {
            let lowest = over_low_box(lengthwise, dt, mesh);
            // Even if the box carried the car's whole weight for the 1.5 s, Coulomb
            // friction at the chassis's Kf (0.9 on asphalt) and tyre drag would take at most
            // 0.9 g 1.5 s = 13 m/s; a stop by the box's face takes all 20.
            assert!(
                lowest > 20.0 - 0.9 * 9.81 * 1.5,
                "lengthwise {lengthwise}, mesh {mesh}, dt 1/{:.0}: the car slowed to {lowest:.2} m/s",
                1.0 / dt
            );
        }
    }
}
