//! An infinite ground plane of any orientation: solid below, air above.

use crate::math::{cos, sin, Vec3};

/// How far the length of a ground plane's normal may be from 1 ([`Plane::validate`]):
/// room for the rounding of a normal computed in `f64` (a normalised vector is within
/// a few 1e-16 of unit length), none for a normal that scales the plane's forces.
pub const PLANE_NORMAL_TOLERANCE: f64 = 1e-9;

/// Why a plane is no ground plane ([`Plane::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlaneError {
    /// The normal or the offset is NaN or infinite.
    NotFinite,
    /// The normal's length is further than [`PLANE_NORMAL_TOLERANCE`] from 1 (a normal
    /// of length 2 halved the wheel loads); [`Plane::from_point_normal`] normalises.
    NotUnit {
        /// The normal's length.
        length: f64,
    },
    /// The normal's z component is not positive: the ground would face sideways or
    /// down.
    NotUpward {
        /// The normal's z component.
        z: f64,
    },
}

impl core::fmt::Display for PlaneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PlaneError::NotFinite => write!(f, "plane: normal and offset must be finite"),
            PlaneError::NotUnit { length } => write!(
                f,
                "plane: normal must be a unit vector (length within {PLANE_NORMAL_TOLERANCE} of 1), its length is {length}"
            ),
            PlaneError::NotUpward { z } => write!(
                f,
                "plane: normal must point up (z > 0) out of the ground, its z is {z}"
            ),
        }
    }
}

impl std::error::Error for PlaneError {}

/// The plane `normal . X = offset`; the solid ground is where `normal . X < offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal pointing out of the ground into the air (world frame). Must have a
    /// positive z component for a ground plane. A ground plane's normal must be unit
    /// length within [`PLANE_NORMAL_TOLERANCE`] ([`Plane::validate`], checked by
    /// [`crate::Terrain::plane`]); a primitive's faces may face any way.
    pub normal: Vec3,
    /// Signed distance of the plane from the world origin along `normal` (m).
    pub offset: f64,
}

impl Plane {
    /// Checks that the plane can be a ground: normal and offset finite, normal of unit
    /// length within [`PLANE_NORMAL_TOLERANCE`], normal's z > 0 (in that order). Not
    /// normalised here: build the plane with [`Plane::from_point_normal`] to normalise
    /// a normal.
    pub fn validate(&self) -> Result<(), PlaneError> {
        if !(self.normal.is_finite() && self.offset.is_finite()) {
            return Err(PlaneError::NotFinite);
        }
        let length = self.normal.length();
        if !((length - 1.0).abs() <= PLANE_NORMAL_TOLERANCE) {
            return Err(PlaneError::NotUnit { length });
        }
        if !(self.normal.z > 0.0) {
            return Err(PlaneError::NotUpward { z: self.normal.z });
        }
        Ok(())
    }

    /// Horizontal ground at height `z` (m).
    pub fn horizontal(z: f64) -> Plane {
        Plane {
            normal: Vec3::Z,
            offset: z,
        }
    }

    /// The plane through `point` with outward normal `normal` (normalised here; a zero
    /// normal stays zero, which [`Plane::validate`] refuses).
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
