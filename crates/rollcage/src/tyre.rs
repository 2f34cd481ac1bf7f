//! Tyre forces in the ground plane: cornering (eq. (3)-(6), R4), propulsion (eq. (7)-(8),
//! R6), braking (MODEL.md section 7), slope friction (eq. (9)-(10)), rolling resistance,
//! and the friction limit of reading R5 that bounds them all.
//!
//! Every function returns a scalar along one axis of the tyre's ground frame
//! ([`TyreFrame`]); the step applies `f_long * rolling + f_lat * side` at the contact
//! point, so each term's torque is `a x F` (eq. (6), (8), (10)).

use crate::math::{atan2, sin_cos, tan, Vec3};

/// The tyre's axes in the ground plane under it (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TyreFrame {
    /// i: rolling direction, the heading h turned by the steering angle about the body
    /// up axis and projected onto the ground plane (unit).
    pub rolling: Vec3,
    /// s: side direction, `N x i`, pointing to the tyre's left in the ground plane (unit).
    pub side: Vec3,
}

impl TyreFrame {
    /// Builds the frame from the body's forward and left axes (world), the road-wheel
    /// steering angle (rad, + = left) and the ground normal N. `None` when the wheel's
    /// rolling direction is perpendicular to the ground (car on its side or nose).
    #[inline]
    pub fn new(forward_w: Vec3, left_w: Vec3, steer: f64, normal: Vec3) -> Option<TyreFrame> {
        let dir = if steer == 0.0 {
            forward_w
        } else {
            let (s, c) = sin_cos(steer);
            forward_w * c + left_w * s
        };
        TyreFrame::from_heading(dir, normal)
    }

    /// The frame from the wheel's heading `dir_w` (unit, world: the body's forward axis
    /// turned by the steering angle about the body's up axis) and the ground normal N;
    /// [`TyreFrame::new`] with the heading's cosine and sine already taken.
    #[inline]
    pub fn from_heading(dir: Vec3, normal: Vec3) -> Option<TyreFrame> {
        let rolling = dir.reject_from(normal);
        let len2 = rolling.length_squared();
        if len2 < 1e-6 {
            return None;
        }
        let rolling = rolling * (1.0 / crate::math::sqrt(len2));
        Some(TyreFrame {
            rolling,
            side: normal.cross(rolling),
        })
    }
}

/// Road-wheel angles of the front wheels (rad, + = left) for a steering angle `steer`
/// of the virtual centre wheel (rad). With full Ackermann (`ackermann = 1`) each wheel
/// at lateral offset `y` (m, body frame, + = left) points at the turn centre
/// `R = wheelbase / tan(steer)` to the side of the rear axle: `tan(delta) = L / (R - y)`,
/// with `delta` on the side of `steer`. When the centre lies between the inner wheel
/// and the car's middle (`|R| < |y|`: a short wheelbase at a large steer) the inner
/// wheel turns past a quarter turn, still pointing at the centre, rather than flipping
/// to the other side. `ackermann = 0` gives both wheels `steer`.
#[inline]
pub fn road_wheel_angles(
    steer: f64,
    wheelbase: f64,
    y_left: f64,
    y_right: f64,
    ackermann: f64,
) -> [f64; 2] {
    if steer == 0.0 || ackermann == 0.0 {
        return [steer, steer];
    }
    let radius = wheelbase / tan(steer);
    // For |R| > |y| this is atan(L / (R - y)) bit for bit (libm's atan2 of a positive x
    // is the arc tangent of y / x, and atan is odd); past it the angle goes on growing.
    let side = if steer > 0.0 { 1.0 } else { -1.0 };
    let angle = |y: f64| {
        let exact = side * atan2(wheelbase, side * (radius - y));
        steer + ackermann * (exact - steer)
    };
    [angle(y_left), angle(y_right)]
}

/// Reading R4: the slip angle between the tyre's rolling direction and the contact
/// point's velocity in the ground plane, from its longitudinal and lateral components
/// (m/s). Positive when the contact point moves to the tyre's left; in [-pi/2, pi/2]
/// also when rolling backwards (eq. (4)'s range).
#[inline]
pub fn slip_angle(v_long: f64, v_lat: f64) -> f64 {
    atan2(v_lat, v_long.abs())
}

/// Cornering force, eq. (5) with R4: `F_a = Ka Kf m v^2 angle`, with m the load the wheel
/// carries divided by g, v the contact point's ground-plane speed and `angle` the slip
/// angle. The force turns the velocity towards the rolling direction, so its side
/// component has the opposite sign of the slip angle. Returns the force along `side` (N).
#[inline]
pub fn cornering_force(
    cornering_constant: f64,
    mu: f64,
    load: f64,
    gravity: f64,
    speed_sq: f64,
    slip: f64,
) -> f64 {
    -cornering_constant * mu * (load / gravity) * speed_sq * slip
}

/// Propulsion, eq. (7) with R6: `F_p = Kf E` along the rolling direction of a driven
/// wheel, split evenly over the driven wheels; `throttle` in [0, 1], negative force in
/// reverse. Returns the force along `rolling` (N).
#[inline]
pub fn propulsion_force(
    mu: f64,
    drive_force: f64,
    throttle: f64,
    driven: usize,
    reverse: bool,
) -> f64 {
    let f = mu * drive_force * throttle / driven as f64;
    if reverse {
        -f
    } else {
        f
    }
}

/// Slope friction, eq. (9): `F_s = -(m g . s) s`, the side friction that keeps a car from
/// sliding sideways down a side slope. `mass_share` is this wheel's share of the car's
/// mass (by load), so the four shares together give the paper's whole-car force.
/// Returns the force along `side` (N).
#[inline]
pub fn slope_friction(mass_share: f64, gravity_w: Vec3, side: Vec3) -> f64 {
    -mass_share * gravity_w.dot(side)
}

/// Rolling resistance `c_rr * load` against the rolling velocity `v_long` (m/s), limited
/// to `stop_force`, the force that would stop the rolling within this step (R5: it
/// never reverses the motion). Returns the force along `rolling` (N).
#[inline]
pub fn rolling_resistance(c_rr: f64, load: f64, v_long: f64, stop_force: f64) -> f64 {
    let f = (c_rr * load).min(stop_force);
    if v_long > 0.0 {
        -f
    } else if v_long < 0.0 {
        f
    } else {
        0.0
    }
}

/// Braking (MODEL.md section 7): a force against the travel of a braked tyre up to its
/// `capacity` (N). `hold_force` is the force along `rolling` that would bring the tyre's
/// rolling velocity to zero by the end of this step, given every other force on it
/// (R5): the brake supplies it up to its capacity, so a braked car stops without
/// rebounding and stands on a slope. Returns the force along `rolling` (N).
#[inline]
pub fn brake_force(capacity: f64, hold_force: f64) -> f64 {
    hold_force.clamp(-capacity, capacity)
}

/// The paper-literal brake (MODEL.md section 7: against the travel, proportional to the
/// car's weight and to the ground friction): `mu * capacity` against the rolling
/// velocity `v_long` (m/s), `capacity` (N) being the brake's share of the weight-scaled
/// brake force, not capped by the tyre's grip. Like rolling resistance it is limited to
/// `stop_force`, the force that would stop the rolling within this step (R5's numerical
/// half, which the paper-literal readings keep): it never reverses the motion. Returns
/// the force along `rolling` (N).
#[inline]
pub fn brake_force_literal(mu: f64, capacity: f64, v_long: f64, stop_force: f64) -> f64 {
    let f = (mu * capacity).min(stop_force);
    if v_long > 0.0 {
        -f
    } else if v_long < 0.0 {
        f
    } else {
        0.0
    }
}

/// Reading R5's friction circle: scales the tyre's longitudinal and lateral forces (N)
/// down together so their resultant is at most `limit = mu * load` (N).
#[inline]
pub fn friction_circle(f_long: f64, f_lat: f64, limit: f64) -> (f64, f64) {
    let mag2 = f_long * f_long + f_lat * f_lat;
    if mag2 > limit * limit {
        let s = limit / crate::math::sqrt(mag2);
        (f_long * s, f_lat * s)
    } else {
        (f_long, f_lat)
    }
}

/// Limits `force` to `bound` in magnitude (R5's no-reversal bound on a dynamic friction
/// term).
#[inline]
pub fn bounded(force: f64, bound: f64) -> f64 {
    force.clamp(-bound, bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ackermann_angles_point_both_front_wheels_at_one_turn_centre() {
        let (l, half_track) = (2.8, 0.8);
        let [left, right] = road_wheel_angles(0.3, l, half_track, -half_track, 1.0);
        // The centre is R = L / tan(0.3) to the left of the rear axle; the inner (left)
        // wheel turns more. Both wheels' axes pass through it (exact up to rounding).
        let r = l / 0.3f64.tan();
        assert!(left > 0.3 && right < 0.3);
        assert!((l / left.tan() - (r - half_track)).abs() < 1e-9);
        assert!((l / right.tan() - (r + half_track)).abs() < 1e-9);
        assert_eq!(road_wheel_angles(0.3, l, 0.8, -0.8, 0.0), [0.3, 0.3]);
        let [l2, r2] = road_wheel_angles(-0.3, l, half_track, -half_track, 1.0);
        assert!(
            (l2 + right).abs() < 1e-12 && (r2 + left).abs() < 1e-12,
            "mirror image"
        );
    }

    #[test]
    fn a_front_wheel_inside_the_turn_centre_turns_past_a_quarter_turn_instead_of_flipping() {
        // Wheelbase 2 m, front wheels 0.85 m either side, steer 1.2 rad: the turn centre
        // R = 2 / tan(1.2) = 0.78 m lies inside the left wheel (0.85 m).
        let (l, y) = (2.0, 0.85);
        let r = l / 1.2f64.tan();
        assert!(r < y);
        let [left, right] = road_wheel_angles(1.2, l, y, -y, 1.0);
        assert!(left > core::f64::consts::FRAC_PI_2 && right > 0.0 && right < 1.2);
        // Each wheel's axle (normal to its heading) passes through the centre (0, R),
        // seen from the wheel at (L, y): -L cos(delta) + (R - y) sin(delta) = 0, up to
        // the rounding of terms of about 2 m.
        for (delta, y) in [(left, y), (right, -y)] {
            assert!((-l * delta.cos() + (r - y) * delta.sin()).abs() < 1e-12);
        }
        // The angles grow with the steer through the quarter turn (no jump), and the
        // right turn is the mirror image.
        let mut last = 0.0;
        for k in 1..=120 {
            let [a, _] = road_wheel_angles(0.01 * k as f64, l, y, -y, 1.0);
            assert!(
                a > last && a - last < 0.05,
                "steer {}: {last} -> {a}",
                0.01 * k as f64
            );
            last = a;
        }
        let [l2, r2] = road_wheel_angles(-1.2, l, y, -y, 1.0);
        assert!((l2 + right).abs() < 1e-15 && (r2 + left).abs() < 1e-15);
    }

    #[test]
    fn cornering_force_matches_the_hand_computed_value() {
        // Ka 0.4, mu 0.9, load 3678.75 N (375 kg * 9.81), v = 20 m/s, slip 0.05 rad:
        // F = -0.4 * 0.9 * 375 * 400 * 0.05 = -2700 N.
        let f = cornering_force(0.4, 0.9, 375.0 * 9.81, 9.81, 400.0, 0.05);
        assert!((f + 2700.0).abs() < 1e-9);
    }

    #[test]
    fn slip_angle_stays_within_a_quarter_turn_when_rolling_backwards() {
        assert!((slip_angle(-10.0, 1.0) - slip_angle(10.0, 1.0)).abs() < 1e-15);
        assert!((slip_angle(0.0, 2.0) - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn propulsion_is_friction_times_engine_force_split_over_driven_wheels() {
        // Kf E / 2 = 0.9 * 6000 / 2 = 2700 N per wheel; reverse flips the sign.
        assert!((propulsion_force(0.9, 6000.0, 1.0, 2, false) - 2700.0).abs() < 1e-12);
        assert!((propulsion_force(0.9, 6000.0, 0.5, 2, true) + 1350.0).abs() < 1e-12);
    }

    #[test]
    fn slope_friction_cancels_the_side_component_of_gravity() {
        let theta: f64 = 0.25;
        let side = Vec3::new(0.0, theta.cos(), theta.sin()); // left side uphill
        let g = Vec3::new(0.0, 0.0, -9.81);
        let f = slope_friction(375.0, g, side);
        // m g sin(theta) up the slope along +side.
        assert!((f - 375.0 * 9.81 * theta.sin()).abs() < 1e-9);
    }

    #[test]
    fn friction_circle_scales_the_resultant_to_the_limit() {
        let (a, b) = friction_circle(3000.0, 4000.0, 2500.0);
        assert!(((a * a + b * b).sqrt() - 2500.0).abs() < 1e-9);
        assert!((a / b - 0.75).abs() < 1e-12);
        assert_eq!(friction_circle(30.0, 40.0, 2500.0), (30.0, 40.0));
    }

    #[test]
    fn the_literal_brake_scales_with_the_ground_friction_and_never_reverses() {
        // mu 0.5 of a 10 kN capacity: 5 kN against the travel, either way.
        assert_eq!(brake_force_literal(0.5, 10_000.0, 3.0, 1e9), -5000.0);
        assert_eq!(brake_force_literal(0.5, 10_000.0, -3.0, 1e9), 5000.0);
        // Nearly stopped: only the force that stops it within the step.
        assert_eq!(brake_force_literal(0.5, 10_000.0, 0.01, 40.0), -40.0);
        assert_eq!(brake_force_literal(0.5, 10_000.0, 0.0, 40.0), 0.0);
    }

    #[test]
    fn brake_holds_up_to_its_capacity_and_rolling_resistance_never_reverses() {
        assert_eq!(brake_force(1000.0, -400.0), -400.0);
        assert_eq!(brake_force(1000.0, 4000.0), 1000.0);
        assert_eq!(rolling_resistance(0.012, 4000.0, 2.0, 10.0), -10.0);
        assert_eq!(rolling_resistance(0.012, 4000.0, -2.0, 1e9), 48.0);
    }
}
