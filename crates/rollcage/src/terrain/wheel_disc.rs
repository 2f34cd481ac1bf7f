//! The ground a wheel's disc meets (reading R1 with the wheel's shape): the wheel as a
//! disc of its radius in its own plane (the plane of its rolling direction and the
//! suspension axis), moved down the suspension axis until its rim first touches the
//! terrain. A ray along the axis sees only the ground under the wheel's centre, so at
//! an edge (a kerb, a ramp's end, a step in a mesh) its contact jumps: the ray misses
//! the edge until the axis passes it, then meets the ground a step lower or higher in
//! one step. The disc meets the edge with its rim first and rolls over it, so the
//! compression and the contact point move continuously; PhysX's suspension sweeps and
//! Jolt's cylinder caster give wheels a shape for the same reason.
//!
//! The query works in the wheel's plane: each solid near the disc is cut by that plane
//! into segments (a triangle's cut is one segment, a convex primitive's cut a polygon),
//! and the disc's first touch is the earliest of a circle moving down against each
//! segment's face (the circle's centre reaching the segment's line offset by the
//! radius) and against each segment's end (the centre reaching a circle of the radius
//! around it). Only the rim within 60 degrees of the axis touches
//! ([`WHEEL_DISC_MIN_NORMAL_COS`]), so a wall beside the wheel is the chassis box's to
//! meet, as it is for a ray.

use super::{Ground, Primitive, Terrain, TerrainHit};
use crate::math::{sqrt, Vec3};

/// The cosine of the steepest contact a wheel's rim takes (60 degrees from the
/// suspension axis): ground met further round the rim (a wall beside the wheel, the
/// ground beside a car on its side, whose wheels lie almost flat) cannot be taken up by
/// the suspension's travel along its axis; the chassis box meets it. A kerb up to half
/// the wheel's radius high is met within this angle from its first touch.
pub const WHEEL_DISC_MIN_NORMAL_COS: f64 = 0.5;

/// The cosine from which a rim contact carries its whole load (about 46 degrees from
/// the axis); see [`wheel_disc_load_share`].
pub const WHEEL_DISC_FULL_NORMAL_COS: f64 = 0.7;

/// The share of its spring's load (0 to 1) a wheel disc's contact carries, from the
/// cosine between its normal and the suspension axis (up): 0 at and beyond
/// [`WHEEL_DISC_MIN_NORMAL_COS`], 1 from [`WHEEL_DISC_FULL_NORMAL_COS`], and a
/// smoothstep between. A contact that appears at the steepest angle (a car on its side
/// rocking a wheel's rim against the ground) then takes its load up gradually: switched
/// on whole, the spring's load pumped energy into the rocking (measured in the soak).
#[inline]
pub fn wheel_disc_load_share(normal_cos: f64) -> f64 {
    let x = (normal_cos - WHEEL_DISC_MIN_NORMAL_COS)
        / (WHEEL_DISC_FULL_NORMAL_COS - WHEEL_DISC_MIN_NORMAL_COS);
    if !(x > 0.0) {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// Where a touch came from, for its friction.
#[derive(Clone, Copy, Debug)]
enum Source {
    /// The plane or heightfield ground (the friction map at the point).
    Ground,
    /// A mesh triangle, by its index as given.
    MeshTriangle(u32),
    /// A primitive, by its Kf.
    Primitive(f64),
}

/// The earliest touch so far.
#[derive(Clone, Copy, Debug)]
struct Touch {
    /// How far the disc's lowest point has moved from the mount along the axis (m);
    /// negative when the disc overlaps the ground at its start.
    distance: f64,
    /// The point of the ground touched (m, world).
    point: Vec3,
    /// Unit contact normal (world): the face's outward normal, or at a segment's end the
    /// direction from it to the disc's centre.
    normal: Vec3,
    /// What was touched, for its friction.
    source: Source,
}

/// A disc of `radius` in the plane through `mount` spanned by `forward` and `up`,
/// its centre at `mount + up * (radius - s)` after its lowest point has moved `s` down
/// the axis (`0 <= s <= max_dist`, as a ray's distance from the mount).
struct Disc {
    /// The suspension's mount (m, world).
    mount: Vec3,
    /// The wheel's rolling direction (unit, world, perpendicular to `up`).
    forward: Vec3,
    /// Up the suspension axis (unit, world).
    up: Vec3,
    /// Normal of the disc's plane (`forward x up`, unit, world).
    axle: Vec3,
    /// The wheel's radius (m, > 0).
    radius: f64,
    /// How far the lowest point may move down the axis (m).
    max_dist: f64,
}

/// A point in the disc's plane: along `forward` and along `up` from the mount (m).
type Uv = (f64, f64);

impl Disc {
    /// World point `p` in the disc's plane coordinates (its part along the axle is
    /// dropped).
    #[inline]
    fn to_plane(&self, p: Vec3) -> Uv {
        let d = p - self.mount;
        (d.dot(self.forward), d.dot(self.up))
    }

    /// The world point of plane coordinates `(u, w)`.
    #[inline]
    fn to_world(&self, (u, w): Uv) -> Vec3 {
        self.mount + self.forward * u + self.up * w
    }

    /// Whether a touch at `s` beats `best`: within the cast, and at most a radius before
    /// its start (a disc overlapping ground a little above the mount, as a ray's origin
    /// inside the ground, is at its start; ground further up is above the wheel).
    #[inline]
    fn better(&self, s: f64, best: &Option<Touch>) -> bool {
        s >= -self.radius && s <= self.max_dist && best.is_none_or(|b| s < b.distance)
    }

    /// The face of outward normal `n` (unit, world) along the line through `p` in the
    /// disc's plane, and within the segment `p`-`q` unless `q` is `None` (a whole line,
    /// the cut of an infinite plane).
    fn face(&self, p: Uv, q: Option<Uv>, n: Vec3, source: Source, best: &mut Option<Touch>) {
        let (nu, nw) = (n.dot(self.forward), n.dot(self.up));
        let rho = sqrt(nu * nu + nw * nw);
        // The rim meets only faces turned up along the axis, within the steepest contact.
        if !(nw >= WHEEL_DISC_MIN_NORMAL_COS) {
            return;
        }
        let (nu, nw) = (nu / rho, nw / rho);
        let r = self.radius;
        // The centre (0, r - s) a radius in front of the line: nu (0 - pu) + nw (r - s -
        // pw) = r.
        let s = r - p.1 - (r + nu * p.0) / nw;
        if !self.better(s, best) {
            return;
        }
        let t = (-r * nu, r - s - r * nw);
        if let Some(q) = q {
            let (eu, ew) = (q.0 - p.0, q.1 - p.1);
            let len2 = eu * eu + ew * ew;
            let along = (t.0 - p.0) * eu + (t.1 - p.1) * ew;
            // Off the segment (or a segment of no length): its ends are tested on their
            // own.
            if !(len2 > 0.0) || along < 0.0 || along > len2 {
                return;
            }
        }
        *best = Some(Touch {
            distance: s,
            point: self.to_world(t),
            normal: n,
            source,
        });
    }

    /// The end `v` of a segment on the face of outward normal `n` (unit, world): the
    /// rim meets it when the centre is a radius from it, above it along the axis.
    fn end(&self, v: Uv, n: Vec3, source: Source, best: &mut Option<Touch>) {
        let r = self.radius;
        let (pu, pw) = v;
        // Beside the disc (or at its centre's level, where the rim meets it sideways).
        if !(pu * pu < r * r) {
            return;
        }
        let h = sqrt(r * r - pu * pu);
        let s = r - pw - h;
        if !self.better(s, best) {
            return;
        }
        // From the end to the centre, in the plane (unit), given the face's tilt across
        // the plane (its normal's part along the axle) so a touch at the end of a face
        // tilted sideways keeps that tilt.
        let (qu, qw) = (-pu / r, h / r);
        let (nu, nw, na) = (n.dot(self.forward), n.dot(self.up), n.dot(self.axle));
        let rho = sqrt(nu * nu + nw * nw);
        let normal =
            (self.forward * (rho * qu) + self.up * (rho * qw) + self.axle * na).normalize_or_zero();
        if !(normal.dot(self.up) >= WHEEL_DISC_MIN_NORMAL_COS) {
            return;
        }
        *best = Some(Touch {
            distance: s,
            point: self.to_world(v),
            normal,
            source,
        });
    }

    /// A triangle (corners in the world, outward unit normal `n`): its cut by the
    /// disc's plane, its face and its two ends.
    fn triangle(&self, c: [Vec3; 3], n: Vec3, source: Source, best: &mut Option<Touch>) {
        let d = c.map(|v| (v - self.mount).dot(self.axle));
        let mut cut = [(0.0, 0.0); 2];
        let mut k = 0;
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            if (d[i] >= 0.0) != (d[j] >= 0.0) && k < 2 {
                let f = d[i] / (d[i] - d[j]);
                cut[k] = self.to_plane(c[i] + (c[j] - c[i]) * f);
                k += 1;
            }
        }
        if k < 2 {
            return;
        }
        self.face(cut[0], Some(cut[1]), n, source, best);
        self.end(cut[0], n, source, best);
        self.end(cut[1], n, source, best);
    }

    /// A convex primitive: its cut by the disc's plane within the window the disc
    /// sweeps, a polygon whose edges on the primitive's faces are tested, and whose
    /// corners between two such edges.
    fn primitive(&self, prim: &Primitive, best: &mut Option<Touch>) {
        // Up to the window's 4 corners and one more per face clipped by.
        const MAX: usize = 4 + 6;
        let r = self.radius;
        let (w_lo, w_hi) = (-self.max_dist - r, 3.0 * r);
        // The polygon: corners and, for the edge from each corner to the next, the
        // face it lies on (`None` for the window's own edges).
        let mut pts: [Uv; MAX] = [(0.0, 0.0); MAX];
        let mut tags: [Option<usize>; MAX] = [None; MAX];
        let window = [
            (-2.0 * r, w_lo),
            (2.0 * r, w_lo),
            (2.0 * r, w_hi),
            (-2.0 * r, w_hi),
        ];
        pts[..4].copy_from_slice(&window);
        let mut len = 4;
        let faces = prim.faces();
        for (k, pl) in faces.iter().enumerate() {
            // Inside where a u + b w <= c.
            let (a, b) = (pl.normal.dot(self.forward), pl.normal.dot(self.up));
            let c = pl.offset - pl.normal.dot(self.mount);
            let inside = |p: Uv| a * p.0 + b * p.1 <= c;
            let (mut out_pts, mut out_tags) = ([(0.0, 0.0); MAX], [None; MAX]);
            let mut n = 0;
            for i in 0..len {
                let (p, q, tag) = (pts[i], pts[(i + 1) % len], tags[i]);
                let (pin, qin) = (inside(p), inside(q));
                let cross = || {
                    let (fp, fq) = (a * p.0 + b * p.1 - c, a * q.0 + b * q.1 - c);
                    let f = fp / (fp - fq);
                    (p.0 + (q.0 - p.0) * f, p.1 + (q.1 - p.1) * f)
                };
                if pin {
                    if n < MAX {
                        out_pts[n] = p;
                        out_tags[n] = tag;
                        n += 1;
                    }
                    if !qin && n < MAX {
                        out_pts[n] = cross();
                        out_tags[n] = Some(k);
                        n += 1;
                    }
                } else if qin && n < MAX {
                    out_pts[n] = cross();
                    out_tags[n] = tag;
                    n += 1;
                }
            }
            if n < 3 {
                return;
            }
            pts = out_pts;
            tags = out_tags;
            len = n;
        }
        let source = Source::Primitive(prim.surface().friction);
        for i in 0..len {
            let Some(k) = tags[i] else { continue };
            let n = faces[k].normal;
            let (p, q) = (pts[i], pts[(i + 1) % len]);
            self.face(p, Some(q), n, source, best);
            // A corner between two faces; its other edge tests the other face's tilt
            // too (the same distance, the earlier one kept).
            if tags[(i + len - 1) % len].is_some() {
                self.end(p, n, source, best);
            }
            if tags[(i + 1) % len].is_some() {
                self.end(q, n, source, best);
            }
        }
    }
}

impl Terrain {
    /// The first ground a wheel's disc meets as it moves down its suspension axis
    /// (reading R1 with the wheel's shape, `GroundPlaneReading::WheelDisc`): a disc of
    /// `radius` (m) in the plane through `mount` (m, world) spanned by `forward` (unit,
    /// world, the wheel's rolling direction) and `-down` (`down` unit and perpendicular
    /// to `forward`), its lowest point starting at the mount and moving along `down`
    /// for up to `max_dist` (m), as [`Terrain::raycast`]'s segment does. The hit's
    /// distance is how far that lowest point moved (so a disc on level ground gives the
    /// ray's distance), its point the ground touched, on the rim, and its normal the
    /// face's (or at an edge, from the edge to the disc's centre). A mount inside the
    /// terrain hits at distance 0, as the ray does, and so does a disc already
    /// overlapping the ground at its start. A `forward` not perpendicular to `down` is
    /// made so; with `forward` along `down`, or a radius of 0, it is [`Terrain::raycast`].
    pub fn disc_cast(
        &self,
        mount: Vec3,
        down: Vec3,
        forward: Vec3,
        radius: f64,
        max_dist: f64,
    ) -> Option<TerrainHit> {
        // `forward` made perpendicular to `down` (and unit), so a disc given a tilted
        // rolling direction lies in the plane the caller meant; one along the axis has
        // no plane, and the disc is a ray. A radius below 0 (or NaN) is a ray too.
        let forward = (forward - down * forward.dot(down)).normalize_or_zero();
        let radius = radius.max(0.0);
        if forward == Vec3::ZERO || radius == 0.0 {
            return self.raycast(mount, down, max_dist);
        }
        let up = -down;
        let disc = Disc {
            mount,
            forward,
            up,
            axle: forward.cross(up),
            radius,
            max_dist,
        };
        // What the disc sweeps, and what it may overlap at its start: a radius either
        // side along `forward`, from the lowest point's end up to two radii above the
        // mount.
        let corners = [
            mount + forward * radius + up * (2.0 * radius),
            mount - forward * radius + up * (2.0 * radius),
            mount + forward * radius + down * max_dist,
            mount - forward * radius + down * max_dist,
        ];
        let lo = corners[1..].iter().fold(corners[0], |a, &b| a.min(b));
        let hi = corners[1..].iter().fold(corners[0], |a, &b| a.max(b));
        if lo.z > self.top {
            return None;
        }
        if let Some(p) = self.penetration(mount) {
            return Some(TerrainHit {
                distance: 0.0,
                point: mount,
                normal: p.normal,
                friction: p.friction,
            });
        }
        let mut best: Option<Touch> = None;
        match &self.ground {
            Ground::None => {}
            Ground::Plane(pl) => {
                let (a, b) = (pl.normal.dot(forward), pl.normal.dot(up));
                let c = pl.offset - pl.normal.dot(mount);
                // The point of the cut line nearest the mount.
                let k = c / (a * a + b * b);
                if k.is_finite() {
                    disc.face((a * k, b * k), None, pl.normal, Source::Ground, &mut best);
                }
            }
            Ground::Heightfield(h) => h.for_each_triangle_in(lo, hi, |c, n| {
                disc.triangle(c, n, Source::Ground, &mut best)
            }),
            Ground::Mesh(m) => m.for_each_triangle_in(lo, hi, |c, n, k| {
                disc.triangle(c, n, Source::MeshTriangle(k), &mut best)
            }),
        }
        for prim in &self.primitives {
            let (plo, phi) = prim.bounds();
            if phi.x >= lo.x
                && plo.x <= hi.x
                && phi.y >= lo.y
                && plo.y <= hi.y
                && phi.z >= lo.z
                && plo.z <= hi.z
            {
                disc.primitive(prim, &mut best);
            }
        }
        let b = best?;
        let friction = match (b.source, &self.ground) {
            (Source::Primitive(kf), _) => kf,
            (Source::MeshTriangle(k), Ground::Mesh(m)) => {
                self.mesh_friction_at(m, k, b.point.x, b.point.y)
            }
            _ => self.ground_friction_at(b.point.x, b.point.y),
        };
        Some(TerrainHit {
            distance: b.distance.max(0.0),
            point: b.point,
            normal: b.normal,
            friction,
        })
    }
}
