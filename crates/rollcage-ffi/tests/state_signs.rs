//! The signs and ranges the header gives the fields of `RcVehicleState` and
//! `RcWheelState`, checked on drives whose sign is known without the model: a car
//! facing up a slope has its nose up, one across a slope rising to its left has its
//! right side down, wheels roll forward when the car drives forward, a front wheel
//! steered into a left turn points left of where its contact point goes, and with the
//! paper's reading R5 (no friction limit) a tyre may use more than its friction limit.

mod common;

use common::{ok, serial};
use rollcage_ffi::*;

const DT: f64 = 1.0 / 240.0;

/// A world on a plane `z = sx x + sy y` (a 100 m square heightfield), one car at the
/// origin facing +x.
fn slope(sx: f64, sy: f64) -> RcWorld {
    let n = 101u32;
    let grid = RcTerrainGrid {
        origin: [-50.0, -50.0],
        cell_size: 1.0,
        nx: n,
        ny: n,
        ..RcTerrainGrid::default()
    };
    let heights: Vec<f64> = (0..n * n)
        .map(|k| sx * ((k % n) as f64 - 50.0) + sy * ((k / n) as f64 - 50.0))
        .collect();
    let mut w = 0;
    // SAFETY: pointers valid for the lengths given; null surfaces, palette, primitives.
    unsafe {
        ok(
            rc_world_create_heightfield(
                &grid,
                size_of::<RcTerrainGrid>(),
                heights.as_ptr(),
                heights.len(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0,
                std::ptr::null(),
                0,
                0,
                &mut w,
            ),
            "heightfield",
        );
    }
    ok(rc_world_set_vehicle_count(w, 1), "count");
    ok(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "place");
    w
}

fn state(w: RcWorld) -> RcVehicleState {
    let mut s = RcVehicleState::default();
    // SAFETY: valid out pointer of the right size.
    ok(
        unsafe { rc_vehicle_get_state(w, 0, &mut s, size_of::<RcVehicleState>()) },
        "state",
    );
    s
}

fn drive(w: RcWorld, c: RcControls, steps: u32) {
    // SAFETY: valid controls of the right size.
    ok(
        unsafe { rc_vehicle_set_controls(w, 0, &c, size_of::<RcControls>()) },
        "controls",
    );
    ok(rc_world_step(w, DT, steps), "step");
}

#[test]
fn pitch_is_positive_nose_down_and_roll_positive_right_side_down() {
    let _g = serial();
    // Braked on a 0.2 slope (11.3 degrees), the body sits close to the ground's angle;
    // 0.03 rad allows for the sag of the springs, which tilts it a little more.
    let held = RcControls {
        brake: 1.0,
        ..RcControls::default()
    };
    let angle = 0.2f64.atan();
    let up = slope(0.2, 0.0); // rises ahead: nose up
    drive(up, held, 240);
    let s = state(up);
    assert!(
        (s.pitch + angle).abs() < 0.03,
        "facing uphill: pitch {}",
        s.pitch
    );
    let across = slope(0.0, 0.2); // rises to the left: right side down
    drive(across, held, 240);
    let s = state(across);
    assert!(
        (s.roll - angle).abs() < 0.03,
        "left side up: roll {}",
        s.roll
    );
    for w in [up, across] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn wheels_spin_positive_forward_and_a_front_wheel_in_a_left_turn_has_negative_slip() {
    let _g = serial();
    let w = slope(0.0, 0.0);
    drive(
        w,
        RcControls {
            throttle: 1.0,
            ..RcControls::default()
        },
        480,
    );
    let s = state(w);
    assert!(s.forward_speed > 5.0, "forward speed {}", s.forward_speed);
    let radius = rollcage::VehicleParams::sedan().wheel_radius;
    for (k, wheel) in s.wheels.iter().enumerate() {
        // Rolling: spin rate = v / r, within 5 % (pitch and the drive's slip).
        let rolling = s.forward_speed / radius;
        assert!(
            (wheel.spin_rate - rolling).abs() < 0.05 * rolling
                && (-std::f64::consts::PI..std::f64::consts::PI).contains(&wheel.spin_angle),
            "wheel {k} forward: spin rate {} (rolling {rolling:.1}), spin angle {}",
            wheel.spin_rate,
            wheel.spin_angle
        );
    }
    drive(
        w,
        RcControls {
            throttle: 0.3,
            steer: 1.0,
            ..RcControls::default()
        },
        240,
    );
    let s = state(w);
    assert!(
        s.angular_velocity[2] > 0.1,
        "turning left: yaw rate {}",
        s.angular_velocity[2]
    );
    for k in 0..2 {
        let wheel = s.wheels[k];
        assert!(
            wheel.steer_angle > 0.0 && wheel.slip_angle < 0.0,
            "front wheel {k} in a left turn: steer {}, slip {} (the contact point moves to \
             the tyre's right)",
            wheel.steer_angle,
            wheel.slip_angle
        );
    }
    drive(
        w,
        RcControls {
            throttle: 1.0,
            reverse: 1.0,
            ..RcControls::default()
        },
        1200,
    );
    let s = state(w);
    assert!(
        s.forward_speed < -1.0,
        "reversing: forward speed {}",
        s.forward_speed
    );
    assert!(
        s.wheels.iter().all(|w| w.spin_rate < 0.0),
        "reversing: wheels spin backwards"
    );
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn friction_used_stays_within_one_only_with_the_friction_limit_on() {
    let _g = serial();
    let mut most = [0.0f64; 2];
    for (k, paper) in [0u32, 1].into_iter().enumerate() {
        let w = slope(0.0, 0.0);
        let mut p = RcParams::from_params(&rollcage::VehicleParams::sedan());
        // SAFETY: valid params of the right size.
        unsafe {
            ok(
                rc_params_set_paper_readings(&mut p, size_of::<RcParams>(), paper),
                "readings",
            );
            ok(rc_world_set_params(w, &p, size_of::<RcParams>()), "params");
        }
        drive(
            w,
            RcControls {
                throttle: 1.0,
                ..RcControls::default()
            },
            1200,
        );
        for _ in 0..240 {
            drive(
                w,
                RcControls {
                    throttle: 1.0,
                    steer: 1.0,
                    ..RcControls::default()
                },
                1,
            );
            for wheel in state(w).wheels {
                most[k] = most[k].max(wheel.friction_used);
            }
        }
        ok(rc_world_destroy(w), "destroy");
    }
    // With the limit on a tyre force is capped at mu * load: 1 exactly, to rounding.
    assert!(
        most[0] <= 1.0 + 1e-12,
        "friction limit on: most friction used {}",
        most[0]
    );
    // Off (the paper's reading), full lock at speed asks far more than mu * load.
    assert!(
        most[1] > 1.5,
        "friction limit off: most friction used {}",
        most[1]
    );
}
