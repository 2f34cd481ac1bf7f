//! An infinite ground plane of any orientation: solid below, air above.

use crate::math::{cos, sin, Vec3};

/// The plane `normal . X = offset`; the solid ground is where `normal . X < offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal pointing out of the ground into the air (world frame). Must have a
    /// positive z component for a ground plane.
    pub normal: Vec3,
    /// Signed distance of the plane from the world origin along `normal` (m).
    pub offset: f64,
}

impl Plane {
    /// Horizontal ground at height `z` (m).
    pub fn horizontal(z: f64) -> Plane {
        Plane {
            normal: Vec3::Z,
            offset: z,
        }
    }

    /// The plane through `point` with outward normal `normal` (normalised here).
    pub fn from_point_normal(point: Vec3, normal: Vec3) -> Plane {
        let n = normal.normalize_or_zero();
        Plane {
            normal: n,
            offset: n.dot(point),
        }
    }

    /// A slope through the world origin rising by `angle` radians (0 <= angle < pi/2)
    /// towards the horizontal compass direction `heading` (radians from +x towards +y).
    /// Example: `Plane::slope(0.26, 0.0)` climbs 15 degrees towards +x.
    pub fn slope(angle: f64, heading: f64) -> Plane {
        let (sa, ca) = (sin(angle), cos(angle));
        let (sh, ch) = (sin(heading), cos(heading));
        // Uphill direction u = (ch, sh, 0); the normal tilts away from it.
        Plane {
            normal: Vec3::new(-sa * ch, -sa * sh, ca),
            offset: 0.0,
        }
    }

    /// Signed height of `p` above the plane, measured along the normal (m).
    #[inline]
    pub fn signed_distance(&self, p: Vec3) -> f64 {
        self.normal.dot(p) - self.offset
    }

    /// Height of the plane under world (x, y), or `None` for a vertical plane.
    #[inline]
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        let n = self.normal;
        if n.z > 1e-9 {
            Some((self.offset - n.x * x - n.y * y) / n.z)
        } else {
            None
        }
    }

    /// Distance along the unit direction `dir` from `origin` to the plane, when the ray
    /// starts above the plane and meets it within `max_dist`.
    #[inline]
    pub fn raycast(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<f64> {
        let d0 = self.signed_distance(origin);
        let dn = self.normal.dot(dir);
        if d0 < 0.0 || dn >= 0.0 {
            return None;
        }
        let t = -d0 / dn;
        (t <= max_dist).then_some(t)
    }
}
