//! Drivers: control logic that turns (time, vehicle state) into [`Controls`] each step,
//! for the open-loop schedule and the standard manoeuvres of [`DriverSpec`].
//!
//! Drivers compute with `rollcage::math` (pure-Rust libm), not std's platform math, so a
//! closed-loop scenario gives the same controls, and the same run, on every platform.
//!
//! Closed-loop drivers share two helpers: a speed controller (throttle from a
//! drag-and-rolling-resistance feed-forward plus a proportional term; brake when more
//! than 0.5 m/s too fast) and pure-pursuit steering towards a look-ahead point.

use rollcage::math::{atan, atan2, cos, sin};
use rollcage::{Controls, VehicleParams, VehicleState};

use crate::spec::{DriverSpec, SchedulePoint, TurnSpec};

/// A driver with its memory (where it is on its path, what it froze).
#[derive(Clone, Debug)]
pub struct Driver {
    spec: DriverSpec,
    /// Start pose (x, y, yaw rad).
    start: [f64; 3],
    /// Index of the path segment the car is on (path follower).
    segment: usize,
    /// Throttle frozen at the step (step steer).
    frozen_throttle: Option<f64>,
    /// Integral of the radial error over time (m s, steady-state circle), and the time
    /// it was last updated (s).
    radial_integral: f64,
    last_t: Option<f64>,
}

/// Value at `t` of a piecewise-linear schedule (0 when empty).
pub fn schedule_value(points: &[SchedulePoint], t: f64) -> f64 {
    match points {
        [] => 0.0,
        [first, ..] if t <= first[0] => first[1],
        [.., last] if t >= last[0] => last[1],
        _ => {
            let k = points.partition_point(|p| p[0] <= t).max(1);
            let (a, b) = (points[k - 1], points[k]);
            let u = (t - a[0]) / (b[0] - a[0]);
            a[1] + u * (b[1] - a[1])
        }
    }
}

/// Throttle and brake that hold `target` (m/s) at forward speed `v`.
fn hold_speed(p: &VehicleParams, s: &VehicleState, target: f64) -> (f64, f64) {
    let v = s.forward_speed();
    let g = p.gravity_w.length();
    let mu = s
        .wheels
        .iter()
        .map(|w| w.surface_friction)
        .fold(0.0, f64::max)
        .max(0.05)
        * p.tyre_grip;
    // Force that balances drag and rolling resistance at the target, as a throttle share.
    let resist = p.drag_constant * target * target + p.rolling_resistance * p.mass * g;
    let full = (mu * p.drive_force).max(1.0);
    let err = target - v;
    let throttle = (resist / full + 0.5 * err).clamp(0.0, 1.0);
    let brake = if err < -0.5 {
        (-0.3 * err).clamp(0.0, 1.0)
    } else {
        0.0
    };
    if brake > 0.0 {
        (0.0, brake)
    } else {
        (throttle, 0.0)
    }
}

/// Steer input that points the front axle at world point `target` (pure pursuit).
fn pursue(p: &VehicleParams, s: &VehicleState, target: [f64; 2]) -> f64 {
    let h = s.heading_w();
    let yaw = atan2(h.y, h.x);
    let (dx, dy) = (target[0] - s.position_w.x, target[1] - s.position_w.y);
    let ld = dx.hypot(dy).max(1e-3);
    let alpha = atan2(dy, dx) - yaw;
    let alpha = atan2(sin(alpha), cos(alpha));
    let delta = atan(2.0 * p.wheelbase() * sin(alpha) / ld);
    let sign = if s.forward_speed() < -0.1 { -1.0 } else { 1.0 };
    (sign * delta / p.max_steer_angle.max(1e-6)).clamp(-1.0, 1.0)
}

/// A steer value that ramps from 0 at `t0` towards `to` at `rate` (per second).
fn ramp(t: f64, t0: f64, from: f64, to: f64, rate: f64) -> f64 {
    if t <= t0 {
        return from;
    }
    let step = rate * (t - t0);
    if to >= from {
        (from + step).min(to)
    } else {
        (from - step).max(to)
    }
}

impl Driver {
    /// A driver for a vehicle that starts at (x, y) facing `yaw` (rad).
    pub fn new(spec: DriverSpec, x: f64, y: f64, yaw: f64) -> Driver {
        Driver {
            spec,
            start: [x, y, yaw],
            segment: 0,
            frozen_throttle: None,
            radial_integral: 0.0,
            last_t: None,
        }
    }

    /// The controls at time `t` (s) for a vehicle with `params` in `state`.
    pub fn controls(&mut self, t: f64, p: &VehicleParams, s: &VehicleState) -> Controls {
        let mut c = Controls::default();
        match &self.spec {
            DriverSpec::Schedule {
                throttle,
                brake,
                steer,
                handbrake,
                reverse,
            } => {
                c.throttle = schedule_value(throttle, t);
                c.brake = schedule_value(brake, t);
                c.steer = schedule_value(steer, t);
                c.handbrake = schedule_value(handbrake, t);
                c.reverse = *reverse;
            }
            DriverSpec::ConstantSpeed { speed, steer } => {
                (c.throttle, c.brake) = hold_speed(p, s, *speed);
                c.steer = *steer;
            }
            DriverSpec::PathFollower {
                speed,
                waypoints,
                lookahead,
                stop_at_end,
            } => {
                let pos = [s.position_w.x, s.position_w.y];
                // Advance the segment while the car is past its end.
                while self.segment + 2 < waypoints.len() {
                    let (a, b) = (waypoints[self.segment], waypoints[self.segment + 1]);
                    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
                    let along = (pos[0] - a[0]) * ux + (pos[1] - a[1]) * uy;
                    if along >= ux * ux + uy * uy {
                        self.segment += 1;
                    } else {
                        break;
                    }
                }
                // Walk `lookahead` metres along the path from the car's projection.
                let seg = self.segment.min(waypoints.len() - 2);
                let (a, b) = (waypoints[seg], waypoints[seg + 1]);
                let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
                let len = ux.hypot(uy).max(1e-9);
                let along = (((pos[0] - a[0]) * ux + (pos[1] - a[1]) * uy) / len).max(0.0);
                let mut remaining = along + lookahead;
                let mut target = *waypoints.last().unwrap_or(&b);
                for k in seg..waypoints.len() - 1 {
                    let (a, b) = (waypoints[k], waypoints[k + 1]);
                    let l = (b[0] - a[0]).hypot(b[1] - a[1]);
                    if remaining <= l && l > 0.0 {
                        let u = remaining / l;
                        target = [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
                        break;
                    }
                    remaining -= l;
                }
                let end = *waypoints.last().unwrap_or(&b);
                let to_end = (end[0] - pos[0]).hypot(end[1] - pos[1]);
                let on_last = seg + 2 >= waypoints.len();
                let mut v_target = *speed;
                if *stop_at_end && on_last {
                    // Slow down to stop at the end: v = sqrt(2 a d) with a = 3 m/s^2.
                    let past = along >= len;
                    v_target = if past {
                        0.0
                    } else {
                        v_target.min((6.0 * to_end).sqrt())
                    };
                }
                (c.throttle, c.brake) = hold_speed(p, s, v_target);
                if *stop_at_end && on_last && (along >= len || to_end < 0.5) {
                    c.throttle = 0.0;
                    c.brake = 1.0;
                }
                c.steer = pursue(p, s, target);
            }
            DriverSpec::SteadyStateCircle {
                radius,
                speed_start,
                speed_rate,
                turn,
            } => {
                let side = if *turn == TurnSpec::Left { 1.0 } else { -1.0 };
                let [x0, y0, yaw0] = self.start;
                // Centre to the turn's side of the start pose.
                let cx = x0 - side * radius * sin(yaw0);
                let cy = y0 + side * radius * cos(yaw0);
                let phi = atan2(s.position_w.y - cy, s.position_w.x - cx);
                let ahead = phi + side * (8.0f64.min(*radius)) / radius;
                let target = [cx + radius * cos(ahead), cy + radius * sin(ahead)];
                (c.throttle, c.brake) = hold_speed(p, s, speed_start + speed_rate * t);
                c.brake = 0.0; // quasi-steady: never brake, only ease off
                               // Pure pursuit alone settles a few per cent wide where the tyres need a
                               // large slip angle (low friction: the model's cornering stiffness scales
                               // with Kf); an integral of the radial error trims it out, bounded so it
                               // cannot wind up once the car can no longer hold the circle.
                let (dx, dy) = (s.position_w.x - cx, s.position_w.y - cy);
                let wide = (dx * dx + dy * dy).sqrt() - radius;
                let dt = self.last_t.map_or(0.0, |t0| (t - t0).max(0.0));
                self.last_t = Some(t);
                self.radial_integral = (self.radial_integral + wide * dt).clamp(-40.0, 40.0);
                c.steer =
                    (pursue(p, s, target) + side * 0.02 * self.radial_integral).clamp(-1.0, 1.0);
            }
            DriverSpec::StepSteer {
                speed,
                steer,
                at,
                rise_time,
            } => {
                if t < *at {
                    (c.throttle, c.brake) = hold_speed(p, s, *speed);
                } else {
                    let th = *self
                        .frozen_throttle
                        .get_or_insert_with(|| hold_speed(p, s, *speed).0);
                    c.throttle = th;
                    c.steer = ramp(t, *at, 0.0, *steer, steer.abs() / rise_time);
                }
            }
            DriverSpec::JTurn {
                speed,
                steer,
                at,
                steer_rate,
            } => {
                if t < *at {
                    (c.throttle, c.brake) = hold_speed(p, s, *speed);
                } else {
                    c.steer = ramp(t, *at, 0.0, *steer, *steer_rate);
                }
            }
            DriverSpec::Fishhook {
                speed,
                steer,
                at,
                steer_rate,
                dwell,
                hold,
            } => {
                let a = *steer;
                let rate = *steer_rate;
                let t1 = at + a.abs() / rate; // first peak reached
                let t2 = t1 + dwell; // counter-steer starts
                let t3 = t2 + 2.0 * a.abs() / rate; // counter-steer reached
                let t4 = t3 + hold; // return to centre starts
                c.steer = if t < *at {
                    (c.throttle, c.brake) = hold_speed(p, s, *speed);
                    0.0
                } else if t < t2 {
                    ramp(t, *at, 0.0, a, rate)
                } else if t < t4 {
                    ramp(t, t2, a, -a, rate)
                } else {
                    ramp(t, t4, -a, 0.0, rate)
                };
            }
            DriverSpec::Braking { speed, at, brake } => {
                if t < *at {
                    (c.throttle, c.brake) = hold_speed(p, s, *speed);
                } else {
                    c.brake = *brake;
                }
            }
            DriverSpec::CoastDown {} => {}
            DriverSpec::Parked { brake, handbrake } => {
                c.brake = *brake;
                c.handbrake = *handbrake;
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_interpolates_linearly_and_holds_its_ends() {
        let pts = [[1.0, 0.0], [3.0, 1.0]];
        assert_eq!(schedule_value(&pts, 0.0), 0.0);
        assert!((schedule_value(&pts, 2.0) - 0.5).abs() < 1e-12);
        assert_eq!(schedule_value(&pts, 9.0), 1.0);
        assert_eq!(schedule_value(&[], 2.0), 0.0);
    }

    #[test]
    fn a_schedule_with_a_vertical_step_jumps_at_the_step() {
        // Two points at nearly the same time make a step.
        let pts = [[0.0, 1.0], [5.0, 1.0], [5.001, 0.0]];
        assert_eq!(schedule_value(&pts, 4.999), 1.0);
        assert_eq!(schedule_value(&pts, 5.01), 0.0);
    }
}
