//! Solid boxes and ramps placed on the ground, so a jump or a kerb needs no heightfield.
//!
//! Both are convex polyhedra stored as the planes of their faces (`n . X <= offset`
//! inside). Casts clip the ray against every face (Cyrus-Beck), so they are exact.
//! Downward-facing faces (bottoms) never push: a primitive is solid from above and from
//! the sides, which is what a ramp or a block standing on the ground should be. Place
//! primitives on or into the ground; a floating one is no roof to drive under (a car
//! beneath it is pushed out sideways, not down).

use super::plane::Plane;
use super::surface::Surface;
use crate::math::{sqrt, Quat, Vec3};

/// What a primitive is, in the words a user places it with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A box.
    Box {
        /// Centre (m, world frame).
        center: Vec3,
        /// Half of the edge lengths along the box's own axes (m), each > 0.
        half_extents: Vec3,
        /// Rotation of the box's axes into the world (`rot_wb`).
        rotation: Quat,
    },
    /// A wedge: a ramp whose low edge lies on the ground and which rises in a straight
    /// slope to `height`, ending in a vertical back face.
    Ramp {
        /// Centre of the low (front) edge, on the ground (m, world frame).
        start: Vec3,
        /// Horizontal direction the ramp climbs towards (radians from +x to +y).
        heading: f64,
        /// Horizontal length from the low edge to the back face (m), > 0.
        length: f64,
        /// Width across the climbing direction (m), > 0.
        width: f64,
        /// Height of the top edge above `start` (m), > 0.
        height: f64,
    },
}

/// Errors building a primitive.
#[derive(Clone, Debug, PartialEq)]
pub enum PrimitiveError {
    /// A dimension is not finite and positive, or a position is not finite.
    BadDimension(&'static str),
    /// The surface's Kf is not a number in [0, 1] (it holds the value given).
    BadFriction(f64),
}

impl core::fmt::Display for PrimitiveError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PrimitiveError::BadDimension(what) => {
                write!(f, "primitive: {what} must be finite (and > 0 for a size)")
            }
            PrimitiveError::BadFriction(kf) => {
                write!(
                    f,
                    "primitive: surface friction Kf = {kf} must be a number in [0, 1]"
                )
            }
        }
    }
}

impl std::error::Error for PrimitiveError {}

/// A placed convex solid with its surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    shape: Shape,
    surface: Surface,
    planes: [Plane; 6],
    n_planes: usize,
    aabb_min: Vec3,
    aabb_max: Vec3,
}

impl Primitive {
    /// A box with the given centre, half extents and rotation, made of `surface`
    /// (Kf in [0, 1]; see [`Primitive::new`] for what is refused).
    pub fn cuboid(
        center: Vec3,
        half_extents: Vec3,
        rotation: Quat,
        surface: Surface,
    ) -> Result<Primitive, PrimitiveError> {
        Primitive::new(
            Shape::Box {
                center,
                half_extents,
                rotation,
            },
            surface,
        )
    }

    /// A ramp (see [`Shape::Ramp`]) made of `surface` (Kf in [0, 1]; see
    /// [`Primitive::new`] for what is refused).
    pub fn ramp(
        start: Vec3,
        heading: f64,
        length: f64,
        width: f64,
        height: f64,
        surface: Surface,
    ) -> Result<Primitive, PrimitiveError> {
        Primitive::new(
            Shape::Ramp {
                start,
                heading,
                length,
                width,
                height,
            },
            surface,
        )
    }

    /// Builds the face planes and bounds of `shape`, made of `surface`. Refused: a
    /// size that is not finite and > 0 or a position, heading or rotation that is not
    /// finite ([`PrimitiveError::BadDimension`]), and a surface whose Kf is not a number
    /// in [0, 1] ([`PrimitiveError::BadFriction`], the check
    /// [`FrictionMap::validate`](super::FrictionMap::validate) makes of its palette).
    pub fn new(shape: Shape, surface: Surface) -> Result<Primitive, PrimitiveError> {
        if !surface.has_valid_friction() {
            return Err(PrimitiveError::BadFriction(surface.friction));
        }
        let pos = |x: f64| x > 0.0 && x.is_finite();
        let mut planes = [Plane::horizontal(0.0); 6];
        let corners: Vec<Vec3>;
        let n_planes;
        match shape {
            Shape::Box {
                center,
                half_extents: e,
                rotation,
            } => {
                if !center.is_finite() || !rotation.is_finite() {
                    return Err(PrimitiveError::BadDimension("box centre and rotation"));
                }
                if !(pos(e.x) && pos(e.y) && pos(e.z)) {
                    return Err(PrimitiveError::BadDimension("box half extents"));
                }
                let q = rotation.normalize();
                let axes = [q.rotate(Vec3::X), q.rotate(Vec3::Y), q.rotate(Vec3::Z)];
                let half = [e.x, e.y, e.z];
                for k in 0..3 {
                    planes[2 * k] = Plane {
                        normal: axes[k],
                        offset: axes[k].dot(center) + half[k],
                    };
                    planes[2 * k + 1] = Plane {
                        normal: -axes[k],
                        offset: -axes[k].dot(center) + half[k],
                    };
                }
                n_planes = 6;
                let mut c = Vec::with_capacity(8);
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            c.push(
                                center
                                    + axes[0] * (sx * e.x)
                                    + axes[1] * (sy * e.y)
                                    + axes[2] * (sz * e.z),
                            );
                        }
                    }
                }
                corners = c;
            }
            Shape::Ramp {
                start,
                heading,
                length,
                width,
                height,
            } => {
                if !start.is_finite() || !heading.is_finite() {
                    return Err(PrimitiveError::BadDimension("ramp start and heading"));
                }
                if !(pos(length) && pos(width) && pos(height)) {
                    return Err(PrimitiveError::BadDimension(
                        "ramp length, width and height",
                    ));
                }
                let fwd = Vec3::new(crate::math::cos(heading), crate::math::sin(heading), 0.0);
                let left = Vec3::Z.cross(fwd);
                // Top face: rises by `height` over `length` along fwd.
                let top_n = Vec3::new(-fwd.x * height, -fwd.y * height, length)
                    * (1.0 / sqrt(height * height + length * length));
                planes[0] = Plane::from_point_normal(start, top_n);
                planes[1] = Plane::from_point_normal(start, -Vec3::Z);
                planes[2] = Plane::from_point_normal(start + fwd * length, fwd);
                planes[3] = Plane::from_point_normal(start + left * (0.5 * width), left);
                planes[4] = Plane::from_point_normal(start - left * (0.5 * width), -left);
                n_planes = 5;
                let hw = left * (0.5 * width);
                let back = start + fwd * length;
                corners = vec![
                    start + hw,
                    start - hw,
                    back + hw,
                    back - hw,
                    back + hw + Vec3::Z * height,
                    back - hw + Vec3::Z * height,
                ];
            }
        }
        let mut aabb_min = Vec3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut aabb_max = -aabb_min;
        for c in &corners {
            aabb_min = Vec3::new(
                aabb_min.x.min(c.x),
                aabb_min.y.min(c.y),
                aabb_min.z.min(c.z),
            );
            aabb_max = Vec3::new(
                aabb_max.x.max(c.x),
                aabb_max.y.max(c.y),
                aabb_max.z.max(c.z),
            );
        }
        Ok(Primitive {
            shape,
            surface,
            planes,
            n_planes,
            aabb_min,
            aabb_max,
        })
    }

    /// The shape as it was placed.
    pub fn shape(&self) -> Shape {
        self.shape
    }
    /// The surface it is made of.
    pub fn surface(&self) -> Surface {
        self.surface
    }
    /// World-space bounding box `(min, max)` (m).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.aabb_min, self.aabb_max)
    }
    /// The face planes (outward normals).
    pub fn faces(&self) -> &[Plane] {
        &self.planes[..self.n_planes]
    }

    /// Whether the point lies inside the bounding box grown by `margin`.
    #[inline]
    fn near(&self, p: Vec3, margin: f64) -> bool {
        p.x >= self.aabb_min.x - margin
            && p.y >= self.aabb_min.y - margin
            && p.z >= self.aabb_min.z - margin
            && p.x <= self.aabb_max.x + margin
            && p.y <= self.aabb_max.y + margin
            && p.z <= self.aabb_max.z + margin
    }

    /// How deep `p` is inside, and the outward normal of the face it is nearest to
    /// (downward faces excluded), or `None` when `p` is outside.
    pub fn penetration(&self, p: Vec3) -> Option<(f64, Vec3)> {
        self.penetration_facing(p, None, None)
    }

    /// [`Primitive::penetration`], but with a `reference` point (the body the point
    /// belongs to) the nearest face is taken among the faces whose outside holds the
    /// reference, when there is one: a chassis point that has gone past the middle of a
    /// thin wall is pushed back out the side its body is on, not on through the wall.
    /// With `came_from` (where the point was a step before), the face it came in by
    /// (the last of the faces whose outside held `came_from` that its path crossed) is a
    /// candidate too, and wins when the point is less deep behind it: a body's corner
    /// that crossed a ramp's side while the body's centre was already over the ramp's
    /// top is pushed back out of the side, not up through the top by however deep it
    /// has gone, while an edge that clipped a kerb's side just under its top still goes
    /// out through the top.
    pub(crate) fn penetration_facing(
        &self,
        p: Vec3,
        reference: Option<Vec3>,
        came_from: Option<Vec3>,
    ) -> Option<(f64, Vec3)> {
        if !self.near(p, 0.0) {
            return None;
        }
        self.push_out_face(p, reference, came_from, false)
            .map(|(s, face)| (-s, face.normal))
    }

    /// The face [`Primitive::penetration_facing`] pushes `p` out through, with `p`'s
    /// signed distance to it (m, <= 0). `None` when `p` is in front of a face (outside),
    /// unless `on_surface`: then `p` is taken as a point on the solid's surface, in front
    /// of a face only by rounding, and such a face counts as at depth 0.
    fn push_out_face(
        &self,
        p: Vec3,
        reference: Option<Vec3>,
        came_from: Option<Vec3>,
        on_surface: bool,
    ) -> Option<(f64, &Plane)> {
        let mut best: Option<(f64, &Plane)> = None;
        let mut facing: Option<(f64, &Plane)> = None;
        // (signed distance at `p`, face, fraction of the path at the crossing).
        let mut entry: Option<(f64, &Plane, f64)> = None;
        for pl in self.faces() {
            let mut s = pl.signed_distance(p);
            if s > 0.0 {
                if !on_surface {
                    return None;
                }
                s = 0.0;
            }
            if pl.normal.z >= -0.5 {
                if best.is_none_or(|b| s > b.0) {
                    best = Some((s, pl));
                }
                if reference.is_some_and(|r| pl.signed_distance(r) > 0.0)
                    && facing.is_none_or(|b| s > b.0)
                {
                    facing = Some((s, pl));
                }
                if let Some(q) = came_from {
                    let s0 = pl.signed_distance(q);
                    if s0 > 0.0 {
                        let f = s0 / (s0 - s);
                        if entry.is_none_or(|e| f > e.2) {
                            entry = Some((s, pl, f));
                        }
                    }
                }
            }
        }
        let chosen = facing.or(best)?;
        match entry {
            Some((s_e, face, _)) if s_e > chosen.0 => Some((s_e, face)),
            _ => Some(chosen),
        }
    }

    /// First entry of the segment `origin + t dir` (`dir` unit, `0 <= t <= max_dist`)
    /// into the solid: distance and the normal of the face entered.
    pub fn raycast(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<(f64, Vec3)> {
        self.segment_span(origin, dir, max_dist)
            .map(|(t_enter, _, n)| (t_enter, n))
    }

    /// The part of the segment `origin + t dir` (`dir` unit, `0 <= t <= max_dist`)
    /// inside the solid, for a segment that enters it from outside through a face that
    /// is not a downward one: `(t_enter, t_exit, normal of the face entered)`, with
    /// `t_exit` at most `max_dist`.
    fn segment_span(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<(f64, f64, Vec3)> {
        let end = origin + dir * max_dist;
        let seg_min = Vec3::new(
            origin.x.min(end.x),
            origin.y.min(end.y),
            origin.z.min(end.z),
        );
        let seg_max = Vec3::new(
            origin.x.max(end.x),
            origin.y.max(end.y),
            origin.z.max(end.z),
        );
        if seg_max.x < self.aabb_min.x
            || seg_max.y < self.aabb_min.y
            || seg_max.z < self.aabb_min.z
            || seg_min.x > self.aabb_max.x
            || seg_min.y > self.aabb_max.y
            || seg_min.z > self.aabb_max.z
        {
            return None;
        }
        let mut t_enter = 0.0;
        let mut t_exit = max_dist;
        let mut n_enter: Option<Vec3> = None;
        for pl in self.faces() {
            let s0 = pl.signed_distance(origin);
            let dn = pl.normal.dot(dir);
            if dn == 0.0 {
                if s0 > 0.0 {
                    return None;
                }
                continue;
            }
            let t = -s0 / dn;
            if dn < 0.0 {
                if t > t_enter || n_enter.is_none() && t >= t_enter {
                    t_enter = t;
                    n_enter = Some(pl.normal);
                }
            } else if t < t_exit {
                t_exit = t;
            }
            if t_enter > t_exit {
                return None;
            }
        }
        // A ray that starts inside enters no face; that case is a penetration query.
        let n = n_enter?;
        if n.z < -0.5 {
            return None;
        }
        Some((t_enter, t_exit, n))
    }

    /// A point that moves along the segment `origin + t dir` (`dir` unit,
    /// `0 <= t <= max_dist`) from outside: if it enters the solid, the face it would be
    /// pushed out through, chosen as [`Primitive::penetration_facing`] chooses it at the
    /// last point of the segment inside the solid (its end, or where it leaves), and how
    /// far past that face's plane the segment's end lies (m, along the outward normal;
    /// `t_enter` first). So a path that passes through a thin wall is stopped at the
    /// face it came in by, while a path that grazes under the top of a low box (a
    /// chassis edge over a kerb) is lifted out through the top, as the point would be
    /// if caught inside, not stopped dead by the face it clipped.
    pub(crate) fn swept_penetration(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        reference: Vec3,
    ) -> Option<(f64, f64, Vec3)> {
        let (t_enter, t_exit, _) = self.segment_span(origin, dir, max_dist)?;
        // The segment's last inside point lies on or behind every face, up to rounding.
        let last = origin + dir * t_exit;
        let (_, face) = self.push_out_face(last, Some(reference), Some(origin), true)?;
        let depth = -face.signed_distance(origin + dir * max_dist);
        (depth > 0.0).then_some((t_enter, depth, face.normal))
    }
}
