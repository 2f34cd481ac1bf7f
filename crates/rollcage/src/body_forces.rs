//! Forces on the whole body at its centre of mass: gravity and air resistance.

use crate::math::Vec3;

/// Gravity, eq. (11): `F_g = m g` (N, world), at the centre of mass.
#[inline]
pub fn gravity_force(mass: f64, gravity_w: Vec3) -> Vec3 {
    gravity_w * mass
}

/// Air resistance, eq. (12) read as R7: `F_r = -Kr |v| v` (N, world), at the centre of
/// mass, opposing the velocity (the paper writes it along the heading h).
#[inline]
pub fn air_drag(drag_constant: f64, velocity_w: Vec3) -> Vec3 {
    velocity_w * (-drag_constant * velocity_w.length())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_opposes_velocity_with_the_square_of_speed() {
        let f = air_drag(0.4, Vec3::new(30.0, 0.0, -10.0));
        let speed = (900.0f64 + 100.0).sqrt();
        // |F| = Kr v^2 exactly up to rounding.
        assert!((f.length() - 0.4 * speed * speed).abs() < 1e-9);
        assert!(f.x < 0.0 && f.z > 0.0);
    }

    #[test]
    fn gravity_is_mass_times_g() {
        let f = gravity_force(1500.0, Vec3::new(0.0, 0.0, -9.81));
        assert_eq!(f, Vec3::new(0.0, 0.0, -1500.0 * 9.81));
    }
}
