//! [`VehicleModel`]: validated parameters plus the constants derived from them once, so
//! a step does no validation and no allocation. Immutable; share one across many
//! vehicles (MuJoCo's `mjModel` beside `mjData`).

use crate::math::{Mat3, Vec3};
use crate::params::{ParamError, VehicleParams, BUMP_STOP_STIFFNESS_RATIO, WHEEL_COUNT};

/// Number of chassis contact points: 8 box corners and 12 edge midpoints.
pub const CHASSIS_POINT_COUNT: usize = 20;

/// Validated parameters and derived constants.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleModel {
    params: VehicleParams,
    pub(crate) inv_mass: f64,
    pub(crate) inv_inertia_b: Mat3,
    /// Ks per wheel (N/m).
    pub(crate) spring: [f64; WHEEL_COUNT],
    /// Kd per wheel (N s/m).
    pub(crate) damper: [f64; WHEEL_COUNT],
    /// Bump-stop stiffness per wheel (N/m).
    pub(crate) bump_stop: [f64; WHEEL_COUNT],
    /// Anti-roll bar stiffness of the front and rear axles (N/m); both 0 when the car
    /// has none.
    pub(crate) anti_roll: [f64; 2],
    /// Length of the suspension cast: rest length + wheel radius (m).
    pub(crate) cast_length: f64,
    /// Service brake force per wheel at full brake (N).
    pub(crate) brake_per_wheel: [f64; WHEEL_COUNT],
    /// Handbrake force per wheel at full handbrake (N).
    pub(crate) handbrake_per_wheel: [f64; WHEEL_COUNT],
    /// Chassis contact points (m, body frame).
    pub(crate) chassis_points_b: [Vec3; CHASSIS_POINT_COUNT],
    /// Centre of the chassis box (m, body frame), `params.chassis.center_b`.
    pub(crate) chassis_center_b: Vec3,
    /// Half extents of the chassis box (m, body axes), `params.chassis.half_extents`.
    pub(crate) chassis_half_b: Vec3,
    /// Chassis contact spring per point (N/m).
    pub(crate) chassis_spring: f64,
    /// Chassis contact damper per point (N s/m).
    pub(crate) chassis_damper: f64,
    /// Gravity magnitude (m/s^2).
    pub(crate) gravity: f64,
    /// Wheelbase (m).
    pub(crate) wheelbase: f64,
    /// Lateral offsets of the front wheels from the car's centre line (m, + = left).
    pub(crate) front_offsets: [f64; 2],
}

impl VehicleModel {
    /// Validates `params` and derives the step constants.
    pub fn new(params: VehicleParams) -> Result<VehicleModel, ParamError> {
        params.validate()?;
        let inv_inertia_b = params.inertia_b.inverse().ok_or(ParamError {
            field: "inertia_b".into(),
            reason: "is singular".into(),
        })?;
        let constants = params.suspension_constants();
        let spring = constants.map(|c| c.0);
        let damper = constants.map(|c| c.1);
        let bump_stop = spring.map(|k| k * BUMP_STOP_STIFFNESS_RATIO);
        let front = params.brake_force * params.brake_front_share * 0.5;
        let rear = params.brake_force * (1.0 - params.brake_front_share) * 0.5;
        let hb = params.handbrake_force * 0.5;
        let c = params.chassis;
        let e = c.half_extents;
        let mut pts = [Vec3::ZERO; CHASSIS_POINT_COUNT];
        let mut n = 0;
        // Corners.
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    pts[n] = c.center_b + Vec3::new(sx * e.x, sy * e.y, sz * e.z);
                    n += 1;
                }
            }
        }
        // Edge midpoints: four edges along each axis.
        for (a, b) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            pts[n] = c.center_b + Vec3::new(0.0, a * e.y, b * e.z);
            pts[n + 1] = c.center_b + Vec3::new(a * e.x, 0.0, b * e.z);
            pts[n + 2] = c.center_b + Vec3::new(a * e.x, b * e.y, 0.0);
            n += 3;
        }
        debug_assert_eq!(n, CHASSIS_POINT_COUNT);
        let omega_c = 2.0 * core::f64::consts::PI * params.chassis_contact_frequency_hz;
        let quarter = 0.25 * params.mass;
        Ok(VehicleModel {
            inv_mass: 1.0 / params.mass,
            inv_inertia_b,
            spring,
            damper,
            bump_stop,
            anti_roll: [
                params.anti_roll_stiffness_front,
                params.anti_roll_stiffness_rear,
            ],
            cast_length: params.suspension_rest_length + params.wheel_radius,
            brake_per_wheel: [front, front, rear, rear],
            handbrake_per_wheel: [0.0, 0.0, hb, hb],
            chassis_points_b: pts,
            chassis_center_b: c.center_b,
            chassis_half_b: e,
            chassis_spring: quarter * omega_c * omega_c,
            chassis_damper: 2.0 * params.chassis_contact_damping_ratio * quarter * omega_c,
            gravity: params.gravity_w.length(),
            wheelbase: params.wheelbase(),
            front_offsets: {
                let m = &params.wheel_mounts_b;
                let centre = 0.25 * (m[0].y + m[1].y + m[2].y + m[3].y);
                [m[0].y - centre, m[1].y - centre]
            },
            params,
        })
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// Ks and Kd of each wheel (N/m, N s/m).
    pub fn suspension_constants(&self) -> [(f64, f64); WHEEL_COUNT] {
        core::array::from_fn(|i| (self.spring[i], self.damper[i]))
    }

    /// Chassis contact points (m, body frame).
    pub fn chassis_points_b(&self) -> &[Vec3; CHASSIS_POINT_COUNT] {
        &self.chassis_points_b
    }

    /// The inverse inertia tensor in the world frame for body rotation `rot_wb`.
    #[inline]
    pub(crate) fn inv_inertia_w(&self, rot_wb: &Mat3) -> Mat3 {
        self.inv_inertia_b.rotated_by(rot_wb)
    }
}
