//! Rangefinders (beyond the paper: a sensor, not a force): how far the ground lies from
//! a point of the car along a direction fixed to its body, for a policy that must see
//! the hill, the ramp or the wall ahead, or a host's own driver. A reading is the
//! distance along the ray to the first solid it meets within its range: the ground
//! (plane, heightfield, triangle mesh) or a primitive (box, ramp). Other cars are not
//! seen.
//!
//! A ray over a heightfield walks the cells under it in the order it crosses them
//! (`Terrain::raycast_far`), where a wheel's short cast tests every cell of its
//! segment's bounding box: for a sensor's long ray that box grows with the square of its
//! length (a 60 m ray at 45 degrees over 2 m cells spans some 450 cells, and crosses
//! about 45). A triangle mesh's own cast already walks its hierarchy along long rays.

use crate::math::Vec3;
use crate::state::VehicleState;
use crate::terrain::{Terrain, TerrainHit};

/// Longest range a rangefinder may have (m).
pub const MAX_RANGE: f64 = 1e4;

/// One rangefinder: a ray fixed to the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rangefinder {
    /// Where the ray starts (m, body frame, from the centre of mass; x forward, y left,
    /// z up).
    pub origin_b: Vec3,
    /// Which way it points (body frame; any length above 1e-9, taken as its unit
    /// direction).
    pub direction_b: Vec3,
}

impl Rangefinder {
    /// A ray from `origin_b` (m, body frame) along `direction_b` (body frame).
    pub fn new(origin_b: Vec3, direction_b: Vec3) -> Rangefinder {
        Rangefinder {
            origin_b,
            direction_b,
        }
    }
}

/// Why rangefinders were refused (nothing is read).
#[derive(Clone, Debug, PartialEq)]
pub enum RangefinderError {
    /// Rangefinder `index` starts at a non-finite point.
    BadOrigin {
        /// Which rangefinder.
        index: usize,
    },
    /// Rangefinder `index` has a direction that is not finite or is shorter than 1e-9.
    BadDirection {
        /// Which rangefinder.
        index: usize,
    },
    /// The range (m) is not in (0, [`MAX_RANGE`]].
    BadRange(f64),
    /// The readings' slice has the wrong length.
    WrongLength {
        /// One reading per rangefinder.
        expected: usize,
        /// Length given.
        got: usize,
    },
}

impl core::fmt::Display for RangefinderError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RangefinderError::BadOrigin { index } => {
                write!(f, "rangefinder {index}: its origin is not a finite point")
            }
            RangefinderError::BadDirection { index } => write!(
                f,
                "rangefinder {index}: its direction must be finite and longer than 1e-9"
            ),
            RangefinderError::BadRange(r) => {
                write!(f, "range {r} m must be in (0, {MAX_RANGE}] m")
            }
            RangefinderError::WrongLength { expected, got } => {
                write!(f, "{got} readings given room for, {expected} rangefinders")
            }
        }
    }
}

impl std::error::Error for RangefinderError {}

/// Checks `rays` and `range` (m) as [`read_rangefinders`] needs them, and returns the
/// rays with unit directions.
pub fn checked_rangefinders<'a>(
    rays: &'a [Rangefinder],
    range: f64,
) -> Result<impl Iterator<Item = Rangefinder> + Clone + 'a, RangefinderError> {
    for (index, r) in rays.iter().enumerate() {
        checked_ray(r.origin_b, r.direction_b, range).map_err(|e| match e {
            RangefinderError::BadOrigin { .. } => RangefinderError::BadOrigin { index },
            RangefinderError::BadDirection { .. } => RangefinderError::BadDirection { index },
            e => e,
        })?;
    }
    checked_ray(Vec3::ZERO, Vec3::X, range)?;
    Ok(rays.iter().map(|r| Rangefinder {
        origin_b: r.origin_b,
        direction_b: r.direction_b * (1.0 / r.direction_b.length()),
    }))
}

/// One ray's checks (its errors with index 0): `origin` finite, `direction` finite and
/// longer than 1e-9, `range` (m) in (0, [`MAX_RANGE`]]. Returns the unit direction.
pub fn checked_ray(origin: Vec3, direction: Vec3, range: f64) -> Result<Vec3, RangefinderError> {
    if !(range > 0.0 && range <= MAX_RANGE) {
        return Err(RangefinderError::BadRange(range));
    }
    if !origin.is_finite() {
        return Err(RangefinderError::BadOrigin { index: 0 });
    }
    let len = direction.length();
    if !(len.is_finite() && len > 1e-9) {
        return Err(RangefinderError::BadDirection { index: 0 });
    }
    Ok(direction * (1.0 / len))
}

/// The first solid of `terrain` that the ray from `origin_w` along the unit
/// `direction_w` (world) meets within `range` (m), as [`Terrain::raycast`] gives it (its
/// distance from `origin_w`, 0 where the origin is inside a solid), or `None`; a
/// heightfield walked along the ray (see the module's doc).
pub fn first_hit(
    terrain: &Terrain,
    origin_w: Vec3,
    direction_w: Vec3,
    range: f64,
) -> Option<TerrainHit> {
    // Above the highest solid point and not descending: nothing to meet. Rising, the
    // ray can meet nothing past where it climbs above that point.
    let top = terrain.top();
    let range = if direction_w.z > 0.0 && top.is_finite() {
        range.min((top - origin_w.z) / direction_w.z)
    } else if origin_w.z > top {
        if direction_w.z >= 0.0 {
            return None;
        }
        range
    } else {
        range
    };
    if !(range >= 0.0) {
        return None;
    }
    terrain.raycast_far(origin_w, direction_w, range)
}

/// Writes each rangefinder's reading for a car at `state` on `terrain` into `out` (m;
/// `f64::INFINITY` where the ray meets nothing within `range`), in the order of `rays`,
/// whose directions must be unit ([`checked_rangefinders`]). `out.len() == rays.len()`.
pub fn read_rangefinders(
    terrain: &Terrain,
    state: &VehicleState,
    rays: impl Iterator<Item = Rangefinder>,
    range: f64,
    out: &mut [f64],
) {
    let rotation = state.rotation_wb;
    for (r, o) in rays.zip(out) {
        let origin = state.position_w + rotation.rotate(r.origin_b);
        let direction = rotation.rotate(r.direction_b);
        *o = first_hit(terrain, origin, direction, range).map_or(f64::INFINITY, |h| h.distance);
    }
}
