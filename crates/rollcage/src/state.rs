//! Time-varying state of a vehicle, and the per-wheel outputs renderers and users read.

use crate::integrator::{MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED};
use crate::math::{Quat, Vec3};
use crate::params::WHEEL_COUNT;

/// What one wheel is doing, as of the end of the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelState {
    /// Whether the wheel touched the ground during the last step.
    pub in_contact: bool,
    /// d: spring compression, `rest_length + radius - cast distance` (m, >= 0; 0 when
    /// airborne).
    pub compression: f64,
    /// Length from the mount to the wheel centre along body -z (m), in
    /// `[rest_length - travel, rest_length]`; `rest_length` when airborne. Before the
    /// first step: where [`crate::spawn_state`] stands the wheel, or 0 in a state from
    /// [`VehicleState::at_rest`], which knows no model ([`crate::wheel_pose`] draws that
    /// wheel at the rest length).
    pub suspension_length: f64,
    /// Normal load: magnitude of the contact force of eq. (1) (N, >= 0).
    pub load: f64,
    /// Contact point on the ground (m, world); meaningful when `in_contact`.
    pub contact_point_w: Vec3,
    /// Unit ground normal at the contact (world); meaningful when `in_contact`.
    pub contact_normal_w: Vec3,
    /// Kf of the ground under the wheel (dimensionless).
    pub surface_friction: f64,
    /// Tyre force in the ground plane applied at the contact (N, world): cornering,
    /// propulsion, braking, slope friction and rolling resistance together.
    pub tyre_force_w: Vec3,
    /// |tyre force| / (mu * load): the share of the friction limit in use, in [0, 1]
    /// with the friction limit on (0 when airborne).
    pub friction_used: f64,
    /// Slip angle: angle between the rolling direction and the contact-point velocity
    /// (rad, positive when the contact point moves to the tyre's left, in
    /// [-pi/2, pi/2]).
    pub slip_angle: f64,
    /// Road-wheel steering angle (rad, positive = left).
    pub steer_angle: f64,
    /// Rotation of the wheel about its axle (rad, in [-pi, pi); positive rolls the car
    /// forward).
    pub spin_angle: f64,
    /// Angular speed about the axle (rad/s, positive rolls the car forward).
    pub spin_rate: f64,
}

impl Default for WheelState {
    fn default() -> Self {
        WheelState {
            in_contact: false,
            compression: 0.0,
            suspension_length: 0.0,
            load: 0.0,
            contact_point_w: Vec3::ZERO,
            contact_normal_w: Vec3::Z,
            surface_friction: 0.0,
            tyre_force_w: Vec3::ZERO,
            friction_used: 0.0,
            slip_angle: 0.0,
            steer_angle: 0.0,
            spin_angle: 0.0,
            spin_rate: 0.0,
        }
    }
}

/// Everything that changes while a vehicle drives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleState {
    /// Position of the centre of mass (m, world).
    pub position_w: Vec3,
    /// Orientation: rotates body-frame vectors into the world (`rot_wb`), unit
    /// quaternion stored `[x, y, z, w]`.
    pub rotation_wb: Quat,
    /// Velocity of the centre of mass (m/s, world).
    pub velocity_w: Vec3,
    /// Angular velocity (rad/s, world).
    pub angular_velocity_w: Vec3,
    /// Per-wheel outputs and spin.
    pub wheels: [WheelState; WHEEL_COUNT],
    /// Number of chassis points touching the ground in the last step (0-20).
    pub chassis_contacts: u32,
    /// Time since the car last touched the ground with a wheel or the body (s); 0 while
    /// it touches.
    pub airborne_time: f64,
    /// Simulated time since the state was created (s).
    pub time: f64,
}

impl Default for VehicleState {
    fn default() -> Self {
        VehicleState::at_rest(Vec3::ZERO, Quat::IDENTITY)
    }
}

impl VehicleState {
    /// At rest at `position_w` (centre of mass) with orientation `rotation_wb`.
    pub fn at_rest(position_w: Vec3, rotation_wb: Quat) -> VehicleState {
        VehicleState {
            position_w,
            rotation_wb: rotation_wb.normalize(),
            velocity_w: Vec3::ZERO,
            angular_velocity_w: Vec3::ZERO,
            wheels: [WheelState::default(); WHEEL_COUNT],
            chassis_contacts: 0,
            airborne_time: 0.0,
            time: 0.0,
        }
    }

    /// Body forward axis in the world: the paper's heading vector h.
    #[inline]
    pub fn heading_w(&self) -> Vec3 {
        self.rotation_wb.rotate(Vec3::X)
    }

    /// Body up axis in the world.
    #[inline]
    pub fn up_w(&self) -> Vec3 {
        self.rotation_wb.rotate(Vec3::Z)
    }

    /// Velocity in the body frame (m/s): x forward, y left, z up.
    #[inline]
    pub fn velocity_b(&self) -> Vec3 {
        self.rotation_wb.inverse_rotate(self.velocity_w)
    }

    /// Angular velocity in the body frame (rad/s): roll rate, pitch rate, yaw rate.
    #[inline]
    pub fn angular_velocity_b(&self) -> Vec3 {
        self.rotation_wb.inverse_rotate(self.angular_velocity_w)
    }

    /// Speed (m/s).
    #[inline]
    pub fn speed(&self) -> f64 {
        self.velocity_w.length()
    }

    /// Forward speed, the body-x component of the velocity (m/s, negative in reverse).
    #[inline]
    pub fn forward_speed(&self) -> f64 {
        self.velocity_w.dot(self.heading_w())
    }

    /// Yaw, pitch, roll (rad) in the Z-Y'-X'' convention of ISO 8855: yaw about world z
    /// (positive turns left), pitch positive nose down, roll positive right side down.
    pub fn yaw_pitch_roll(&self) -> (f64, f64, f64) {
        let q = self.rotation_wb;
        let (x, y, z, w) = (q.x, q.y, q.z, q.w);
        let yaw = crate::math::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
        let pitch = crate::math::asin(2.0 * (w * y - z * x));
        let roll = crate::math::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
        (yaw, pitch, roll)
    }

    /// Angle between the body's up axis and the world's up (rad, in [0, pi]): 0 upright,
    /// pi/2 on its side, pi on its roof.
    pub fn tilt(&self) -> f64 {
        crate::math::atan2(
            self.up_w().cross(Vec3::Z).length(),
            self.up_w().dot(Vec3::Z),
        )
    }

    /// Whether neither a wheel nor the body touched the ground in the last step.
    pub fn airborne(&self) -> bool {
        self.chassis_contacts == 0 && !self.wheels.iter().any(|w| w.in_contact)
    }

    /// Whether the speed is at most [`MAX_LINEAR_SPEED`] and the angular speed at most
    /// [`MAX_ANGULAR_SPEED`] (each with 1 % to spare): what the step keeps them to, and
    /// what the batch, the snapshots and the faces accept.
    pub fn speeds_within_bounds(&self) -> bool {
        // 1 % above the bounds: the step's clamps land on them up to rounding.
        let (v, w) = (1.01 * MAX_LINEAR_SPEED, 1.01 * MAX_ANGULAR_SPEED);
        self.velocity_w.length_squared() <= v * v
            && self.angular_velocity_w.length_squared() <= w * w
    }

    /// Whether every number in the state is finite.
    pub fn is_finite(&self) -> bool {
        self.position_w.is_finite()
            && self.rotation_wb.is_finite()
            && self.velocity_w.is_finite()
            && self.angular_velocity_w.is_finite()
            && self
                .wheels
                .iter()
                .all(|w| w.spin_angle.is_finite() && w.spin_rate.is_finite() && w.load.is_finite())
    }
}

/// FNV-1a over 64-bit words: a stable, dependency-free hash for golden values.
#[derive(Clone, Copy, Debug)]
pub struct StateHasher(u64);

impl Default for StateHasher {
    fn default() -> Self {
        StateHasher(0xcbf2_9ce4_8422_2325)
    }
}

impl StateHasher {
    /// Mixes in the bit pattern of `x` (so -0.0 and 0.0 differ, as bits do).
    #[inline]
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    /// Mixes in a 64-bit word, byte by byte, little-endian.
    #[inline]
    pub fn u64(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Mixes in a vector.
    #[inline]
    pub fn vec3(&mut self, v: Vec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl VehicleState {
    /// Hash of every number in the state, bit for bit, in a fixed order: body pose and
    /// velocities, time and airborne time, chassis contacts, then each wheel's fields in
    /// declaration order. Two states hash alike only if they are bit-identical (barring
    /// collisions), so a golden hash pins a whole trajectory.
    pub fn bit_hash(&self) -> u64 {
        let mut h = StateHasher::default();
        self.hash_into(&mut h);
        h.finish()
    }

    /// Mixes this state into `h` (see [`VehicleState::bit_hash`]).
    pub fn hash_into(&self, h: &mut StateHasher) {
        h.vec3(self.position_w);
        let q = self.rotation_wb;
        for c in [q.x, q.y, q.z, q.w] {
            h.f64(c);
        }
        h.vec3(self.velocity_w);
        h.vec3(self.angular_velocity_w);
        h.f64(self.time);
        h.f64(self.airborne_time);
        h.u64(self.chassis_contacts as u64);
        for w in &self.wheels {
            h.u64(w.in_contact as u64);
            h.f64(w.compression);
            h.f64(w.suspension_length);
            h.f64(w.load);
            h.vec3(w.contact_point_w);
            h.vec3(w.contact_normal_w);
            h.f64(w.surface_friction);
            h.vec3(w.tyre_force_w);
            h.f64(w.friction_used);
            h.f64(w.slip_angle);
            h.f64(w.steer_angle);
            h.f64(w.spin_angle);
            h.f64(w.spin_rate);
        }
    }
}
