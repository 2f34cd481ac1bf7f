//! The wheel-ground contact: where the ground is under each wheel (reading R1) and the
//! damped-spring contact force of eq. (1)-(2) (readings R2, R3).

use crate::math::Vec3;
use crate::terrain::{Plane, Terrain, TerrainHit};

/// The ground a wheel's suspension cast met.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelGround {
    /// Distance from the mount to the ground along the suspension axis (m).
    pub distance: f64,
    /// The ground point (m, world).
    pub point: Vec3,
    /// N: unit outward ground normal (world).
    pub normal: Vec3,
    /// Kf of the ground there.
    pub friction: f64,
}

impl From<TerrainHit> for WheelGround {
    /// The ground a cast along the suspension axis met, the hit's distance being the
    /// mount's distance to it.
    #[inline]
    fn from(h: TerrainHit) -> WheelGround {
        WheelGround {
            distance: h.distance,
            point: h.point,
            normal: h.normal,
            friction: h.friction,
        }
    }
}

/// Reading R1 (project default): cast from the mount along the suspension axis
/// `down_w` (unit) for `cast_length` (rest length + wheel radius) and take the exact
/// surface met.
#[inline]
pub fn cast_wheel(
    terrain: &Terrain,
    mount_w: Vec3,
    down_w: Vec3,
    cast_length: f64,
) -> Option<WheelGround> {
    terrain
        .raycast(mount_w, down_w, cast_length)
        .map(WheelGround::from)
}

/// Reading R1 with the wheel's shape (`GroundPlaneReading::WheelDisc`): the wheel as a
/// disc of `radius` in the plane of its rolling direction `forward_w` (unit, world,
/// perpendicular to `down_w`) and the suspension axis, moved down the axis for
/// `cast_length`; the ground its rim meets first ([`Terrain::disc_cast`]). The distance
/// is its lowest point's from the mount, as [`cast_wheel`]'s.
#[inline]
pub fn cast_wheel_disc(
    terrain: &Terrain,
    mount_w: Vec3,
    down_w: Vec3,
    forward_w: Vec3,
    radius: f64,
    cast_length: f64,
) -> Option<WheelGround> {
    terrain
        .disc_cast(mount_w, down_w, forward_w, radius, cast_length)
        .map(WheelGround::from)
}

/// Reading R1 as the paper writes it: the plane through three ground contact points
/// given counter-clockwise seen from above, `N = (P2 - P1) x (P3 - P1)` and
/// `N . (X - P1) = 0`. `None` when the points are collinear or clockwise.
pub fn three_contact_plane(p1: Vec3, p2: Vec3, p3: Vec3) -> Option<Plane> {
    let n = (p2 - p1).cross(p3 - p1);
    if n.z <= 0.0 || n.length_squared() < 1e-18 {
        return None;
    }
    Some(Plane::from_point_normal(p1, n))
}

/// Cast along the suspension axis against the paper's three-contact plane.
#[inline]
pub fn cast_wheel_on_plane(
    plane: &Plane,
    friction: f64,
    mount_w: Vec3,
    down_w: Vec3,
    cast_length: f64,
) -> Option<WheelGround> {
    let d0 = plane.signed_distance(mount_w);
    let t = if d0 <= 0.0 {
        0.0
    } else {
        plane.raycast(mount_w, down_w, cast_length)?
    };
    Some(WheelGround {
        distance: t,
        point: mount_w + down_w * t,
        normal: plane.normal,
        friction,
    })
}

/// The magnitude of the contact force of eq. (1), `Ks d - Kd (v_a . N)`, with a bump
/// stop beyond `travel` and clamped at zero (R3: the ground pushes, never pulls).
/// `compression` is d (m), `normal_velocity` is `v_a . N` (m/s, positive when the
/// wheel moves away from the ground). Returns the load (N, >= 0); the force is
/// `load * N` at the contact point and its torque `a x F_c`, eq. (2).
#[inline]
pub fn contact_force(
    spring: f64,
    damper: f64,
    bump_stop: f64,
    travel: f64,
    compression: f64,
    normal_velocity: f64,
) -> f64 {
    let bump = if compression > travel {
        bump_stop * (compression - travel)
    } else {
        0.0
    };
    (spring * compression + bump - damper * normal_velocity).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_force_is_spring_minus_damper_and_never_pulls() {
        // Ks d - Kd v: 30000 * 0.1 - 2000 * 0.5 = 2000 N.
        assert_eq!(contact_force(30000.0, 2000.0, 3e5, 0.2, 0.1, 0.5), 2000.0);
        // Separating fast: the damper would pull; R3 clamps to zero.
        assert_eq!(contact_force(30000.0, 2000.0, 3e5, 0.2, 0.1, 5.0), 0.0);
        // Past the travel the bump stop adds 3e5 * 0.05.
        let f = contact_force(30000.0, 0.0, 3e5, 0.2, 0.25, 0.0);
        assert!((f - (30000.0 * 0.25 + 3e5 * 0.05)).abs() < 1e-9);
    }

    #[test]
    fn three_contact_plane_equals_the_tilted_plane_it_samples() {
        let tilted = Plane::slope(0.3, 0.8);
        let at = |x: f64, y: f64| Vec3::new(x, y, tilted.height_at(x, y).unwrap());
        // Front left, rear left, rear right: counter-clockwise from above.
        let p = three_contact_plane(at(1.4, 0.8), at(-1.4, 0.8), at(-1.4, -0.8)).unwrap();
        // Cross product of exact points on the plane: equal up to rounding.
        assert!((p.normal - tilted.normal).length() < 1e-12);
        assert!((p.offset - tilted.offset).abs() < 1e-12);
        // Clockwise order is rejected rather than giving a downward normal.
        assert!(three_contact_plane(at(1.4, 0.8), at(-1.4, -0.8), at(-1.4, 0.8)).is_none());
    }
}
