//! A simple path follower for the many-cars mode: pure pursuit of a point a little
//! ahead on a closed path, throttle from the speed error. Kept apart from the world so
//! it can move onto the batch unchanged.

use std::sync::Arc;

use rollcage::{math::atan2, Controls, VehicleModel, VehicleState};

/// How far ahead the pursued point is (m), and how many points a step may advance.
const LOOKAHEAD: f64 = 8.0;
const SEARCH: usize = 16;
/// Tilt (rad) beyond which a car counts as rolled over, and for how long (s) before
/// it is put back on the path.
const ROLLED_TILT: f64 = 1.2;
const ROLLED_TIME: f64 = 2.0;

/// One car's follower.
#[derive(Clone, Debug)]
pub(crate) struct Autopilot {
    path: Arc<Vec<[f64; 2]>>,
    speed: f64,
    cursor: usize,
    rolled: f64,
}

impl Autopilot {
    /// A follower starting from the path point nearest to the car.
    pub fn new(path: Arc<Vec<[f64; 2]>>, speed: f64, state: &VehicleState) -> Autopilot {
        let p = state.position_w;
        let cursor = (0..path.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (path[k][0] - p.x).powi(2) + (path[k][1] - p.y).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0);
        Autopilot {
            path,
            speed,
            cursor,
            rolled: 0.0,
        }
    }

    fn dist2(&self, k: usize, x: f64, y: f64) -> f64 {
        let q = self.path[k % self.path.len()];
        (q[0] - x).powi(2) + (q[1] - y).powi(2)
    }

    /// Controls for this step; moves the cursor along the path.
    pub fn controls(&mut self, model: &VehicleModel, s: &VehicleState) -> Controls {
        let n = self.path.len();
        let (x, y) = (s.position_w.x, s.position_w.y);
        // Advance the cursor to the nearest of the next few points.
        let mut best = self.cursor;
        for k in self.cursor..self.cursor + SEARCH {
            if self.dist2(k, x, y) < self.dist2(best, x, y) {
                best = k;
            }
        }
        self.cursor = best % n;
        // The first point at least LOOKAHEAD away.
        let mut target = self.cursor;
        for k in self.cursor..self.cursor + n {
            target = k % n;
            if self.dist2(target, x, y) >= LOOKAHEAD * LOOKAHEAD {
                break;
            }
        }
        let q = self.path[target];
        let local = s
            .rotation_wb
            .inverse_rotate(rollcage::Vec3::new(q[0] - x, q[1] - y, 0.0));
        let angle = atan2(local.y, local.x);
        let max_steer = model.params().max_steer_angle.max(1e-3);
        let steer = (2.0 * angle / max_steer).clamp(-1.0, 1.0);
        let v = s.forward_speed();
        let err = self.speed - v;
        Controls {
            throttle: (0.5 * err).clamp(0.0, 1.0),
            brake: (-0.3 * err).clamp(0.0, 1.0),
            steer: if steer.is_finite() { steer } else { 0.0 },
            handbrake: 0.0,
            reverse: false,
        }
    }

    /// Whether the car has lain rolled over long enough to be put back.
    pub fn wants_reset(&mut self, s: &VehicleState, dt: f64) -> bool {
        self.rolled = if s.tilt() > ROLLED_TILT {
            self.rolled + dt
        } else {
            0.0
        };
        if self.rolled > ROLLED_TIME {
            self.rolled = 0.0;
            true
        } else {
            false
        }
    }

    /// Where to put the car back: on the path at the cursor, facing along it.
    pub fn reset_pose(&self) -> [f64; 3] {
        let n = self.path.len();
        let a = self.path[self.cursor];
        let b = self.path[(self.cursor + 1) % n];
        [a[0], a[1], atan2(b[1] - a[1], b[0] - a[0])]
    }
}
