//! Rangefinders (beyond the paper: a sensor, not a force): how far the ground lies from
//! a point of the car along a direction fixed to its body, for a policy that must see
//! the hill, the ramp or the wall ahead, or a host's own driver. A reading is the
//! distance along the ray to the first solid it meets within its range: the ground
//! (plane, heightfield, triangle mesh) or a primitive (box, ramp), and, when asked
//! ([`VehicleBoxes`], `Batch::rangefinders_seeing_vehicles`), another car's chassis box.
//!
//! A ray over a heightfield walks the cells under it in the order it crosses them
//! (`Terrain::raycast_far`), where a wheel's short cast tests every cell of its
//! segment's bounding box: for a sensor's long ray that box grows with the square of its
//! length (a 60 m ray at 45 degrees over 2 m cells spans some 450 cells, and crosses
//! about 45). A triangle mesh's own cast already walks its hierarchy along long rays.

use crate::math::{Mat3, Vec3};
use crate::model::VehicleModel;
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
    terrain.raycast_far(origin_w, direction_w, range)
}

/// A world ray's refusal by [`checked_ray`], in the words of the arguments the faces
/// give their world-ray casts (`origin`, `direction`, `max_distance`).
pub fn ray_argument_error(e: &RangefinderError) -> String {
    match e {
        RangefinderError::BadOrigin { .. } => "`origin` must be finite".into(),
        RangefinderError::BadDirection { .. } => {
            "`direction` must be finite and longer than 1e-9".into()
        }
        e => format!("`max_distance`: {e}"),
    }
}

/// Writes each rangefinder's reading for a car at `state` on `terrain` into `out` (m;
/// `f64::INFINITY` where the ray meets nothing within `range`), in the order of `rays`,
/// whose directions must be unit ([`checked_rangefinders`]). `out.len() == rays.len()`.
/// With `vehicles` (and `row`, this car's row in them, which is not seen), the other
/// cars' chassis boxes are seen too.
pub fn read_rangefinders(
    terrain: &Terrain,
    state: &VehicleState,
    rays: impl Iterator<Item = Rangefinder>,
    range: f64,
    out: &mut [f64],
    vehicles: Option<(&VehicleBoxes, usize)>,
) {
    let rotation = state.rotation_wb;
    for (r, o) in rays.zip(out) {
        let origin = state.position_w + rotation.rotate(r.origin_b);
        let direction = rotation.rotate(r.direction_b);
        let ground =
            first_hit(terrain, origin, direction, range).map_or(f64::INFINITY, |h| h.distance);
        *o = match vehicles {
            Some((boxes, row)) => boxes
                .first_hit(origin, direction, ground.min(range), row)
                .unwrap_or(ground),
            None => ground,
        };
    }
}

/// One car's chassis box in the world, for rangefinders to see.
#[derive(Clone, Copy, Debug)]
struct WorldBox {
    /// Lower and upper corners of its world bounding box (m).
    lo: Vec3,
    hi: Vec3,
    /// Centre (m, world) and `rot_wb`.
    centre: Vec3,
    rotation: Mat3,
    /// Half extents (m, body axes).
    half: Vec3,
    /// The car's row.
    row: usize,
}

/// Every car's chassis box at one instant, sorted by the lower x of its world bounding
/// box, for rangefinders that see other cars: a ray tests the boxes whose bounding box
/// overlaps its own, found by a binary search on x.
#[derive(Clone, Debug, Default)]
pub struct VehicleBoxes {
    boxes: Vec<WorldBox>,
    /// The widest bounding box along x (m): a box overlapping `[a, b]` in x starts at or
    /// after `a - widest`.
    widest: f64,
}

impl VehicleBoxes {
    /// The boxes of cars `(model, state)` (their rows in iteration order).
    pub fn new<'a>(cars: impl Iterator<Item = (&'a VehicleModel, VehicleState)>) -> VehicleBoxes {
        let mut boxes: Vec<WorldBox> = cars
            .enumerate()
            .map(|(row, (model, s))| {
                let rotation = s.rotation_wb.to_mat3();
                let centre = s.position_w + rotation.mul_vec(model.chassis_center_b);
                let reach = rotation.abs_mul_vec(model.chassis_half_b);
                WorldBox {
                    lo: centre - reach,
                    hi: centre + reach,
                    centre,
                    rotation,
                    half: model.chassis_half_b,
                    row,
                }
            })
            .collect();
        boxes.sort_by(|a, b| a.lo.x.total_cmp(&b.lo.x).then(a.row.cmp(&b.row)));
        let widest = boxes.iter().map(|b| b.hi.x - b.lo.x).fold(0.0, f64::max);
        VehicleBoxes { boxes, widest }
    }

    /// The distance (m) along the unit `dir` from `origin` to the nearest box met within
    /// `max_dist` other than row `skip`'s, 0 from inside one; `None` if none.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3, max_dist: f64, skip: usize) -> Option<f64> {
        if !(max_dist >= 0.0) || self.boxes.is_empty() {
            return None;
        }
        let end = origin + dir * max_dist;
        let (lo, hi) = (origin.min(end), origin.max(end));
        let from = self.boxes.partition_point(|b| b.lo.x < lo.x - self.widest);
        let mut best: Option<f64> = None;
        for b in &self.boxes[from..] {
            if b.lo.x > hi.x {
                break;
            }
            if b.row == skip
                || b.hi.x < lo.x
                || b.lo.y > hi.y
                || b.hi.y < lo.y
                || b.lo.z > hi.z
                || b.hi.z < lo.z
            {
                continue;
            }
            let limit = best.unwrap_or(max_dist);
            if let Some(t) = ray_box(origin, dir, limit, b) {
                best = Some(t);
            }
        }
        best
    }
}

/// Where the ray `origin + t dir` (`0 <= t <= max_dist`) enters box `b` (slabs along
/// its own axes), 0 from inside; `None` if it misses or enters past `max_dist`.
fn ray_box(origin: Vec3, dir: Vec3, max_dist: f64, b: &WorldBox) -> Option<f64> {
    let rt = b.rotation.transpose();
    let o = rt.mul_vec(origin - b.centre).to_array();
    let d = rt.mul_vec(dir).to_array();
    let h = b.half.to_array();
    let (mut enter, mut exit) = (0.0f64, max_dist);
    for k in 0..3 {
        if d[k] == 0.0 {
            if o[k].abs() > h[k] {
                return None;
            }
        } else {
            let (a, c) = ((-h[k] - o[k]) / d[k], (h[k] - o[k]) / d[k]);
            enter = enter.max(a.min(c));
            exit = exit.min(a.max(c));
        }
    }
    (enter <= exit).then_some(enter)
}
