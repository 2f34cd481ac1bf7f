//! The car as one rigid body during a step: its pose and velocities frozen at the start
//! of the step, and the force and torque accumulated on it by every stage.

use crate::math::{Mat3, Vec3};

/// Pose and velocities at the start of a step, with the quantities the force terms need.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyFrame {
    /// Centre of mass (m, world).
    pub position: Vec3,
    /// `rot_wb` as a matrix.
    pub rotation: Mat3,
    /// Velocity (m/s, world).
    pub velocity: Vec3,
    /// Angular velocity (rad/s, world).
    pub angular_velocity: Vec3,
    /// 1 / mass (1/kg).
    pub inv_mass: f64,
    /// Inverse inertia tensor (world).
    pub inv_inertia: Mat3,
}

impl BodyFrame {
    /// Body-frame vector to world.
    #[inline]
    pub fn rotate_to_world(&self, v_b: Vec3) -> Vec3 {
        self.rotation.mul_vec(v_b)
    }

    /// Body-frame point to world.
    #[inline]
    pub fn point_to_world(&self, p_b: Vec3) -> Vec3 {
        self.position + self.rotation.mul_vec(p_b)
    }

    /// Velocity of the world point `p` moving with the body: `v + omega x a`.
    #[inline]
    pub fn point_velocity(&self, p: Vec3) -> Vec3 {
        self.velocity + self.angular_velocity.cross(p - self.position)
    }

    /// Effective mass of the body at world point `p` along unit direction `u` (kg): the
    /// impulse along `u` at `p` that changes the point's velocity along `u` by 1 m/s.
    #[inline]
    pub fn effective_mass(&self, p: Vec3, u: Vec3) -> f64 {
        let au = (p - self.position).cross(u);
        1.0 / (self.inv_mass + au.dot(self.inv_inertia.mul_vec(au)))
    }
}

/// Force and torque about the centre of mass, summed over the step's force terms.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Wrench {
    /// Total force (N, world).
    pub force: Vec3,
    /// Total torque about the centre of mass (N m, world).
    pub torque: Vec3,
}

impl Wrench {
    /// Adds force `f` acting at world point `p` of a body whose centre of mass is at
    /// `com`: the torque is `T = a x F` with `a = p - com` (eq. (2), (6), (8), (10)).
    #[inline]
    pub fn add_at(&mut self, f: Vec3, p: Vec3, com: Vec3) {
        self.force += f;
        self.torque += (p - com).cross(f);
    }

    /// Adds a force acting at the centre of mass (no torque).
    #[inline]
    pub fn add(&mut self, f: Vec3) {
        self.force += f;
    }
}
