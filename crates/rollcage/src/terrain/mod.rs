//! The ground a vehicle drives on: a plane, a heightfield or a triangle mesh, solid
//! primitives on top, and a friction map. Everything the forces need from the world comes through the
//! three queries here: [`Terrain::raycast`] (suspension, exact on slopes),
//! [`Terrain::penetration`] (chassis points) and [`Terrain::sample`] (height, normal and
//! friction under a point).

mod heightfield;
mod mesh;
mod mesh_grid;
mod plane;
mod primitive;
mod surface;
mod wheel_disc;

pub use heightfield::{GroundSample, Heightfield, HeightfieldError};
pub use mesh::{append_box, MeshError, TriangleMesh, DEFAULT_MESH_THICKNESS};
pub use plane::{Plane, PlaneError, PLANE_NORMAL_TOLERANCE};
pub use primitive::{Primitive, PrimitiveError, Shape};
pub use surface::{FrictionMap, FrictionMapError, Surface};
pub use wheel_disc::{
    wheel_disc_load_share, WHEEL_DISC_FULL_NORMAL_COS, WHEEL_DISC_MIN_NORMAL_COS,
};

use crate::math::Vec3;

/// The base ground shape.
// A terrain holds one `Ground`, never an array of them, so the mesh variant's size
// costs nothing; boxing it would add a pointer chase to every wheel's cast.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Ground {
    /// No ground: only primitives are solid (and a car falls forever beside them).
    None,
    /// An infinite plane.
    Plane(Plane),
    /// A heightfield; outside its grid there is no ground.
    Heightfield(Heightfield),
    /// A triangle mesh (bridges, overhangs, walls); away from its triangles there is
    /// no ground.
    Mesh(TriangleMesh),
}

/// A ray meeting the terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainHit {
    /// Distance from the ray origin to the hit along the ray (m); 0 when the origin is
    /// already inside the ground.
    pub distance: f64,
    /// Hit point (m, world).
    pub point: Vec3,
    /// Unit outward surface normal at the hit (world).
    pub normal: Vec3,
    /// Kf of the surface hit (dimensionless).
    pub friction: f64,
}

/// A point inside the terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainPenetration {
    /// How far inside, measured along `normal` (m, > 0).
    pub depth: f64,
    /// Unit outward normal of the surface to push the point out through (world).
    pub normal: Vec3,
    /// Kf of that surface (dimensionless).
    pub friction: f64,
}

/// Height, normal and friction of the topmost surface under a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainSample {
    /// Height of the top surface (m, world z).
    pub height: f64,
    /// Unit outward normal there (world).
    pub normal: Vec3,
    /// Kf there (dimensionless).
    pub friction: f64,
}

/// The world a vehicle drives in. Immutable while vehicles step; share one across a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    ground: Ground,
    primitives: Vec<Primitive>,
    friction: FrictionMap,
    /// Highest solid point (m): nothing above it can touch the terrain.
    top: f64,
}

impl Default for Terrain {
    /// Flat asphalt at z = 0.
    fn default() -> Self {
        Terrain::flat()
    }
}

impl Terrain {
    /// Builds a terrain over `ground` with asphalt everywhere and no primitives. A plane
    /// ground must pass [`Plane::validate`] (a unit normal with z > 0; its fields are
    /// public, so it is checked here); every other ground was checked when it was
    /// built.
    pub fn new(ground: Ground) -> Result<Terrain, PlaneError> {
        if let Ground::Plane(p) = &ground {
            p.validate()?;
        }
        Ok(Terrain::over(ground))
    }

    /// [`Terrain::new`] over a ground known to be valid.
    fn over(ground: Ground) -> Terrain {
        let mut t = Terrain {
            ground,
            primitives: Vec::new(),
            friction: FrictionMap::uniform(Surface::ASPHALT),
            top: 0.0,
        };
        t.update_top();
        t
    }

    /// Flat asphalt at z = 0.
    pub fn flat() -> Terrain {
        Terrain::over(Ground::Plane(Plane::horizontal(0.0)))
    }

    /// An infinite plane of asphalt. Refused unless it passes [`Plane::validate`]:
    /// normal and offset finite, normal of unit length (within
    /// [`PLANE_NORMAL_TOLERANCE`]; [`Plane::from_point_normal`] normalises one) and
    /// pointing up (z > 0). A normal of length 2 used to halve the wheel loads, and a
    /// downward one to put the car inside the ground.
    pub fn plane(plane: Plane) -> Result<Terrain, PlaneError> {
        Terrain::new(Ground::Plane(plane))
    }

    /// A heightfield.
    pub fn heightfield(hf: Heightfield) -> Terrain {
        Terrain::over(Ground::Heightfield(hf))
    }

    /// A triangle mesh. Its triangles' own surfaces give the friction where it has them
    /// ([`TriangleMesh::with_surfaces`]; the friction map then takes the mesh's palette,
    /// all its first surface); otherwise the friction map applies by world (x, y), so a
    /// bridge has the friction of the ground under it.
    pub fn mesh(mesh: TriangleMesh) -> Terrain {
        let palette = mesh.surfaces().map(|(p, _)| p.to_vec());
        let mut t = Terrain::over(Ground::Mesh(mesh));
        if let Some(palette) = palette {
            t.friction = FrictionMap {
                palette,
                ..FrictionMap::uniform(Surface::ASPHALT)
            };
        }
        t
    }

    /// Kf of the ground at a point of triangle `triangle` of a mesh: its own surface, or
    /// the friction map's at (x, y).
    #[inline]
    fn mesh_friction_at(&self, m: &TriangleMesh, triangle: u32, x: f64, y: f64) -> f64 {
        m.surface_of(triangle)
            .map_or_else(|| self.ground_friction_at(x, y), |s| s.friction)
    }

    /// Replaces the friction map (after validating it).
    pub fn with_friction_map(mut self, map: FrictionMap) -> Result<Terrain, FrictionMapError> {
        map.validate()?;
        self.friction = map;
        Ok(self)
    }

    /// Sets one surface everywhere on the ground. Refused, like a friction map's
    /// palette ([`FrictionMap::validate`]), when its Kf is not a number in [0, 1]
    /// ([`FrictionMapError::BadFriction`]): a NaN Kf would step the car to NaN.
    pub fn with_surface(self, surface: Surface) -> Result<Terrain, FrictionMapError> {
        self.with_friction_map(FrictionMap::uniform(surface))
    }

    /// Adds a box or ramp.
    pub fn with_primitive(mut self, p: Primitive) -> Terrain {
        self.primitives.push(p);
        self.update_top();
        self
    }

    /// Adds a box or ramp in place.
    pub fn add_primitive(&mut self, p: Primitive) {
        self.primitives.push(p);
        self.update_top();
    }

    fn update_top(&mut self) {
        let ground_top = match &self.ground {
            Ground::None => f64::NEG_INFINITY,
            Ground::Plane(p) if p.normal.x == 0.0 && p.normal.y == 0.0 && p.normal.z > 0.0 => {
                p.offset / p.normal.z
            }
            Ground::Plane(_) => f64::INFINITY,
            Ground::Heightfield(h) => h.max_height(),
            Ground::Mesh(m) => m.top(),
        };
        self.top = self
            .primitives
            .iter()
            .map(|p| p.bounds().1.z)
            .fold(ground_top, f64::max);
    }

    /// The base ground.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }
    /// The primitives, in the order added.
    pub fn primitives(&self) -> &[Primitive] {
        &self.primitives
    }
    /// The friction map of the ground.
    pub fn friction_map(&self) -> &FrictionMap {
        &self.friction
    }
    /// Height of the highest solid point (m); `+inf` for a tilted plane.
    pub fn top(&self) -> f64 {
        self.top
    }

    /// Whether the bounding box of any primitive (box, ramp, wall) overlaps the world box
    /// `[lo, hi]` (m).
    #[inline]
    pub(crate) fn primitive_near(&self, lo: Vec3, hi: Vec3) -> bool {
        self.primitives.iter().any(|p| {
            let (a, b) = p.bounds();
            a.x <= hi.x && b.x >= lo.x && a.y <= hi.y && b.y >= lo.y && a.z <= hi.z && b.z >= lo.z
        })
    }

    /// A point moving along the segment `origin + t dir` (`dir` unit,
    /// `0 <= t <= max_dist`) from outside, against the primitives: for the first one it
    /// enters, how far past the face it would be pushed out through the segment's end
    /// lies (m) and that face's outward normal ([`Primitive`]'s `swept_penetration`,
    /// the face chosen with `reference` as [`Terrain::penetration_facing`] does). The
    /// ground is not tested.
    pub(crate) fn primitive_sweep(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        reference: Vec3,
    ) -> Option<(f64, Vec3)> {
        let mut best: Option<(f64, f64, Vec3)> = None;
        for prim in &self.primitives {
            if let Some(hit) = prim.swept_penetration(origin, dir, max_dist, reference) {
                if best.is_none_or(|b| hit.0 < b.0) {
                    best = Some(hit);
                }
            }
        }
        best.map(|(_, depth, normal)| (depth, normal))
    }

    /// A point of a body around `reference` moving along the segment `origin + t dir`
    /// (`dir` unit, `0 <= t <= max_dist`) from outside, against a triangle-mesh ground
    /// ([`TriangleMesh`]'s `swept_penetration`): how far past the face it would be pushed
    /// out through the segment's end lies (m), and that face's outward normal. None on
    /// any other ground, or where the segment enters no triangle.
    pub(crate) fn mesh_sweep(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        reference: Vec3,
    ) -> Option<(f64, Vec3)> {
        match &self.ground {
            Ground::Mesh(m) => m.swept_penetration(origin, dir, max_dist, reference),
            _ => None,
        }
    }

    /// An upper bound of the height of every solid over the world rectangle
    /// `[xmin, xmax] x [ymin, ymax]` (m): a point above it is outside the terrain
    /// ([`Terrain::penetration`] returns `None` for it). Never above [`Terrain::top`].
    pub fn max_height_in(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> f64 {
        let ground = match &self.ground {
            Ground::Heightfield(h) => h.max_height_in(xmin, ymin, xmax, ymax),
            Ground::Mesh(m) => m.max_height_in(xmin, ymin, xmax, ymax).min(m.top()),
            Ground::None => f64::NEG_INFINITY,
            Ground::Plane(_) => return self.top,
        };
        self.primitives
            .iter()
            .map(|p| p.bounds())
            .filter(|(lo, hi)| lo.x <= xmax && hi.x >= xmin && lo.y <= ymax && hi.y >= ymin)
            .map(|(_, hi)| hi.z)
            .fold(ground, f64::max)
    }

    /// Kf of the ground at world (x, y) (ignores primitives).
    #[inline]
    pub fn ground_friction_at(&self, x: f64, y: f64) -> f64 {
        self.friction.surface_at(x, y).friction
    }

    /// First point where the segment `origin + t dir` (`dir` a unit vector,
    /// `0 <= t <= max_dist`) meets the terrain. A segment that starts inside the terrain
    /// hits at distance 0 with the normal of the surface nearest to its origin.
    pub fn raycast(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<TerrainHit> {
        let end_z = origin.z + dir.z * max_dist;
        if origin.z.min(end_z) > self.top {
            return None;
        }
        if self.primitives.is_empty() {
            match &self.ground {
                Ground::Heightfield(h) => {
                    return self.raycast_heightfield(h, origin, dir, max_dist)
                }
                Ground::Mesh(m) => return self.raycast_mesh(m, origin, dir, max_dist),
                _ => {}
            }
        }
        self.raycast_through(origin, dir, max_dist, false)
    }

    /// [`Terrain::raycast`] for long rays (sensors, `crate::rangefinder`): a
    /// heightfield is walked cell by cell along the ray (`Heightfield::walk_cast`)
    /// instead of over the ray's bounding box; other ground as `raycast`.
    pub(crate) fn raycast_far(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<TerrainHit> {
        // Rising, the ray meets nothing past where it climbs above the highest solid
        // point (before its start, if it starts above it).
        let max_dist = if dir.z > 0.0 && self.top.is_finite() {
            max_dist.min((self.top - origin.z) / dir.z)
        } else {
            max_dist
        };
        let end_z = origin.z + dir.z * max_dist;
        if !(max_dist >= 0.0) || origin.z.min(end_z) > self.top {
            return None;
        }
        match &self.ground {
            Ground::Heightfield(_) => self.raycast_through(origin, dir, max_dist, true),
            _ => self.raycast(origin, dir, max_dist),
        }
    }

    /// The general cast: the origin inside a solid (distance 0), else the nearest of the
    /// ground's hit and the primitives'. `walk`: a heightfield walked along the ray.
    fn raycast_through(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        walk: bool,
    ) -> Option<TerrainHit> {
        if let Some(p) = self.penetration(origin) {
            return Some(TerrainHit {
                distance: 0.0,
                point: origin,
                normal: p.normal,
                friction: p.friction,
            });
        }
        let at = |t: f64| origin + dir * t;
        let mut best: Option<(f64, Vec3, f64)> = match &self.ground {
            Ground::None => None,
            Ground::Plane(pl) => pl.raycast(origin, dir, max_dist).map(|t| {
                let p = at(t);
                (t, pl.normal, self.ground_friction_at(p.x, p.y))
            }),
            Ground::Heightfield(h) => if walk {
                h.walk_cast(origin, dir, max_dist)
            } else {
                h.raycast(origin, dir, max_dist)
            }
            .map(|(t, n)| {
                let p = at(t);
                (t, n, self.ground_friction_at(p.x, p.y))
            }),
            Ground::Mesh(m) => m.cast_from(origin, dir, max_dist, false).map(|h| {
                let p = at(h.distance);
                (
                    h.distance,
                    h.normal,
                    self.mesh_friction_at(m, h.triangle, p.x, p.y),
                )
            }),
        };
        for prim in &self.primitives {
            let limit = best.map_or(max_dist, |b| b.0);
            if let Some((t, n)) = prim.raycast(origin, dir, limit) {
                if best.is_none_or(|b| t < b.0) {
                    best = Some((t, n, prim.surface().friction));
                }
            }
        }
        best.map(|(t, n, f)| TerrainHit {
            distance: t,
            point: origin + dir * t,
            normal: n,
            friction: f,
        })
    }

    /// [`Terrain::raycast`] on a bare heightfield (no primitives): the same hits, the
    /// origin's facet tested once without the general penetration query.
    #[inline]
    fn raycast_heightfield(
        &self,
        h: &Heightfield,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
    ) -> Option<TerrainHit> {
        // What `penetration(origin)` finds on a bare heightfield, then the cast, from one
        // lookup of the origin's cell.
        let hit = h.cast_from(origin, dir, max_dist, !(origin.z > self.top))?;
        let point = hit_point(origin, dir, hit.distance, hit.at_origin);
        Some(TerrainHit {
            distance: hit.distance,
            point,
            normal: hit.normal,
            friction: self.ground_friction_at(point.x, point.y),
        })
    }

    /// [`Terrain::raycast`] on a bare mesh (no primitives): the origin's penetration and
    /// the cast in one pass over the mesh's cells.
    #[inline]
    fn raycast_mesh(
        &self,
        m: &TriangleMesh,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
    ) -> Option<TerrainHit> {
        let hit = m.cast_from(origin, dir, max_dist, !(origin.z > self.top))?;
        let point = hit_point(origin, dir, hit.distance, hit.at_origin);
        Some(TerrainHit {
            distance: hit.distance,
            point,
            normal: hit.normal,
            friction: self.mesh_friction_at(m, hit.triangle, point.x, point.y),
        })
    }

    /// Whether world point `p` is inside the terrain, and if so how deep, measured along
    /// the normal of the surface that would push it out. Where a point is inside several
    /// solids (a ramp sunk into a hill), the deepest wins.
    pub fn penetration(&self, p: Vec3) -> Option<TerrainPenetration> {
        self.penetration_facing(p, None, None)
    }

    /// [`Terrain::penetration`] of a point of a body around `reference` (the chassis
    /// box's centre): a primitive pushes the point out through its nearest face among
    /// those with the reference outside them ([`Primitive`]'s `penetration_facing`), so
    /// a chassis point past the middle of a thin wall goes back, not through. The
    /// ground (plane, heightfield, mesh) is as [`Terrain::penetration`] finds it.
    pub(crate) fn penetration_facing(
        &self,
        p: Vec3,
        reference: Option<Vec3>,
        came_from: Option<Vec3>,
    ) -> Option<TerrainPenetration> {
        if p.z > self.top {
            return None;
        }
        let mut best: Option<TerrainPenetration> = match &self.ground {
            Ground::None => None,
            Ground::Plane(pl) => {
                let s = pl.signed_distance(p);
                (s < 0.0).then(|| TerrainPenetration {
                    depth: -s,
                    normal: pl.normal,
                    friction: self.ground_friction_at(p.x, p.y),
                })
            }
            Ground::Heightfield(h) => h.sample_if_above(p.x, p.y, p.z).map(|s| {
                let below = s.height - p.z;
                TerrainPenetration {
                    // Distance to the triangle's plane along its normal.
                    depth: below * s.normal.z,
                    normal: s.normal,
                    friction: self.ground_friction_at(p.x, p.y),
                }
            }),
            Ground::Mesh(m) => m
                .penetration_hit_facing(p, reference)
                .map(|(depth, normal, k)| TerrainPenetration {
                    depth,
                    normal,
                    friction: self.mesh_friction_at(m, k, p.x, p.y),
                }),
        };
        for prim in &self.primitives {
            if let Some((depth, normal)) = prim.penetration_facing(p, reference, came_from) {
                if best.is_none_or(|b| depth > b.depth) {
                    best = Some(TerrainPenetration {
                        depth,
                        normal,
                        friction: prim.surface().friction,
                    });
                }
            }
        }
        best
    }

    /// Height, normal and friction of the topmost surface under world (x, y), found by a
    /// vertical cast from above the terrain; `None` where nothing is below.
    pub fn sample(&self, x: f64, y: f64) -> Option<TerrainSample> {
        let (start_z, bottom) = self.sample_start(x, y)?;
        self.raycast(Vec3::new(x, y, start_z), -Vec3::Z, start_z - bottom)
            .map(|h| TerrainSample {
                height: h.point.z,
                normal: h.normal,
                friction: h.friction,
            })
    }

    /// Where a vertical cast at (x, y) starts (above every solid) and the height it need
    /// not go below; `None` when nothing can be below.
    fn sample_start(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let start_z = match &self.ground {
            Ground::Plane(pl) if self.top.is_infinite() => pl.height_at(x, y)? + 1.0,
            _ => self.top + 1.0,
        };
        let start_z = self
            .primitives
            .iter()
            .map(|p| p.bounds().1.z + 1.0)
            .fold(start_z, f64::max);
        let bottom = match &self.ground {
            Ground::None => self
                .primitives
                .iter()
                .map(|p| p.bounds().0.z)
                .fold(f64::INFINITY, f64::min),
            Ground::Plane(pl) => pl.height_at(x, y).unwrap_or(f64::NEG_INFINITY),
            Ground::Heightfield(h) => h.min_height(),
            Ground::Mesh(m) => m.bottom(),
        } - 1.0;
        (start_z - bottom).is_finite().then_some((start_z, bottom))
    }

    /// Height, normal and friction of the first surface below world (x, y, z), found by
    /// a vertical cast down from `z`: under a bridge or on the lower deck of a mesh, where
    /// [`Terrain::sample`] finds the top. `None` where nothing is below (or `z` is not
    /// finite). A point inside the ground samples itself.
    pub fn sample_below(&self, x: f64, y: f64, z: f64) -> Option<TerrainSample> {
        let top = self.sample_start(x, y)?;
        if !z.is_finite() {
            return None;
        }
        let start = z.min(top.0);
        let depth = start - top.1;
        if !(depth >= 0.0) {
            return None;
        }
        self.raycast(Vec3::new(x, y, start), -Vec3::Z, depth)
            .map(|h| TerrainSample {
                height: h.point.z,
                normal: h.normal,
                friction: h.friction,
            })
    }

    /// Height of the topmost surface under world (x, y) (m).
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        self.sample(x, y).map(|s| s.height)
    }
}

/// Where a cast that met the ground at `distance` did: the origin itself when it started
/// inside (so the point carries no rounding of `dir * 0`).
#[inline]
fn hit_point(origin: Vec3, dir: Vec3, distance: f64, at_origin: bool) -> Vec3 {
    if at_origin {
        origin
    } else {
        origin + dir * distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ramp_on_flat_ground_raises_the_surface_linearly() {
        let ramp = Primitive::ramp(Vec3::ZERO, 0.0, 10.0, 4.0, 2.0, Surface::ASPHALT).unwrap();
        let t = Terrain::flat().with_primitive(ramp);
        // The top face rises 2 m over 10 m: height = 0.2 x.
        for &x in &[0.5, 3.0, 9.5] {
            let s = t.sample(x, 0.3).unwrap();
            assert!((s.height - 0.2 * x).abs() < 1e-9);
            assert!(s.normal.x < 0.0 && s.normal.z > 0.9);
        }
        // Beside it, the flat ground.
        assert!(t.height_at(5.0, 3.0).unwrap().abs() < 1e-12);
    }

    #[test]
    fn a_point_inside_a_box_is_pushed_out_through_the_nearest_side_or_top() {
        let b = Primitive::cuboid(
            Vec3::new(0.0, 0.0, 0.5),
            Vec3::new(2.0, 2.0, 0.5),
            crate::math::Quat::IDENTITY,
            Surface::GRAVEL,
        )
        .unwrap();
        let t = Terrain::new(Ground::None).unwrap().with_primitive(b);
        let p = t.penetration(Vec3::new(0.0, 0.0, 0.9)).unwrap();
        assert!((p.depth - 0.1).abs() < 1e-12 && p.normal == Vec3::Z);
        assert_eq!(p.friction, Surface::GRAVEL.friction);
        let p = t.penetration(Vec3::new(1.95, 0.0, 0.3)).unwrap();
        assert!((p.depth - 0.05).abs() < 1e-12 && p.normal == Vec3::X);
        assert!(t.penetration(Vec3::new(0.0, 0.0, 1.01)).is_none());
    }

    /// Kf values every surface constructor must refuse: NaN, infinities, below 0 and
    /// above 1.
    const BAD_KF: [f64; 6] = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -0.1,
        1.0001,
        2.0,
    ];

    fn surface_with(friction: f64) -> Surface {
        Surface {
            name: "custom",
            friction,
        }
    }

    #[test]
    fn with_surface_refuses_a_kf_that_is_nan_negative_or_above_one() {
        for kf in BAD_KF {
            assert_eq!(
                Terrain::flat().with_surface(surface_with(kf)),
                Err(FrictionMapError::BadFriction { index: 0 }),
                "Kf {kf}"
            );
        }
        for kf in [0.0, 0.5, 1.0] {
            let t = Terrain::flat().with_surface(surface_with(kf)).unwrap();
            assert_eq!(t.sample(0.0, 0.0).unwrap().friction, kf);
        }
    }

    #[test]
    fn primitive_constructors_refuse_a_kf_that_is_nan_negative_or_above_one() {
        for kf in BAD_KF {
            let s = surface_with(kf);
            let want = |r: Result<Primitive, PrimitiveError>| match r {
                Err(PrimitiveError::BadFriction(got)) => assert!(got.total_cmp(&kf).is_eq()),
                other => panic!("Kf {kf}: {other:?}"),
            };
            want(Primitive::ramp(Vec3::ZERO, 0.0, 10.0, 4.0, 2.0, s));
            want(Primitive::cuboid(
                Vec3::ZERO,
                Vec3::splat(1.0),
                crate::math::Quat::IDENTITY,
                s,
            ));
            want(Primitive::new(
                Shape::Ramp {
                    start: Vec3::ZERO,
                    heading: 0.0,
                    length: 1.0,
                    width: 1.0,
                    height: 1.0,
                },
                s,
            ));
        }
        for kf in [0.0, 1.0] {
            assert!(Primitive::ramp(Vec3::ZERO, 0.0, 10.0, 4.0, 2.0, surface_with(kf)).is_ok());
        }
    }

    #[test]
    fn every_surface_the_constructors_accept_survives_a_round_trip_through_bytes() {
        use crate::snapshot::{terrain_from_bytes, terrain_to_bytes};
        for kf in [0.0, 0.37, 1.0] {
            let s = surface_with(kf);
            let t = Terrain::flat()
                .with_surface(s)
                .unwrap()
                .with_primitive(Primitive::ramp(Vec3::ZERO, 0.0, 10.0, 4.0, 2.0, s).unwrap());
            assert_eq!(terrain_from_bytes(&terrain_to_bytes(&t)), Ok(t));
        }
    }

    #[test]
    fn a_friction_grid_whose_cell_count_overflows_is_too_large_not_a_panic_or_a_wrap() {
        let big = usize::MAX / 2 + 1;
        assert_eq!(
            FrictionMap::standard([0.0; 2], 1.0, big, 4),
            Err(FrictionMapError::TooLarge { nx: big, ny: 4 })
        );
        // Fits in a usize, but is more bytes than a Vec holds.
        let quarter = usize::MAX / 4 + 1;
        assert_eq!(
            FrictionMap::standard([0.0; 2], 1.0, quarter, 2),
            Err(FrictionMapError::TooLarge { nx: quarter, ny: 2 })
        );
        // The fields are public: `validate` checks them the same way (`big * 4` wraps
        // to 0 in release, which an empty cell list used to match).
        let mut map = FrictionMap::uniform(Surface::ASPHALT);
        (map.nx, map.ny) = (big, 4);
        assert_eq!(
            map.validate(),
            Err(FrictionMapError::TooLarge { nx: big, ny: 4 })
        );
        assert_eq!(
            Terrain::flat().with_friction_map(map),
            Err(FrictionMapError::TooLarge { nx: big, ny: 4 })
        );
        assert_eq!(
            FrictionMap::standard([0.0; 2], 0.0, 2, 2),
            Err(FrictionMapError::BadGrid)
        );
        assert_eq!(
            FrictionMap::standard([f64::NAN, 0.0], 1.0, 2, 2),
            Err(FrictionMapError::BadGrid)
        );
        let ok = FrictionMap::standard([0.0; 2], 1.0, 3, 2).unwrap();
        assert_eq!(ok.cells, vec![0; 6]);
    }

    #[test]
    fn a_ground_plane_must_have_a_finite_unit_upward_normal() {
        let plane = |x: f64, y: f64, z: f64| Plane {
            normal: Vec3::new(x, y, z),
            offset: 0.0,
        };
        for (p, want) in [
            (plane(0.0, 0.0, 2.0), PlaneError::NotUnit { length: 2.0 }),
            (plane(0.0, 0.0, 0.5), PlaneError::NotUnit { length: 0.5 }),
            (plane(0.0, 0.0, 0.0), PlaneError::NotUnit { length: 0.0 }),
            (plane(0.0, 0.0, -1.0), PlaneError::NotUpward { z: -1.0 }),
            (plane(1.0, 0.0, 0.0), PlaneError::NotUpward { z: 0.0 }),
            (plane(0.0, 0.0, f64::NAN), PlaneError::NotFinite),
            (plane(0.0, f64::INFINITY, 1.0), PlaneError::NotFinite),
            (
                Plane {
                    normal: Vec3::Z,
                    offset: f64::NAN,
                },
                PlaneError::NotFinite,
            ),
            (
                Plane::from_point_normal(Vec3::ZERO, Vec3::ZERO),
                PlaneError::NotUnit { length: 0.0 },
            ),
            (
                Plane::slope(2.0, 0.0),
                PlaneError::NotUpward {
                    z: crate::math::cos(2.0),
                },
            ),
        ] {
            assert_eq!(Terrain::plane(p), Err(want), "{p:?}");
            assert_eq!(Terrain::new(Ground::Plane(p)), Err(want), "{p:?}");
            assert!(!want.to_string().is_empty());
        }
        // What the constructors build passes, and the ground is the plane given.
        for p in [
            Plane::horizontal(1.5),
            Plane::slope(0.26, 0.7),
            Plane::from_point_normal(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.1, -0.2, 3.0)),
            plane(0.6, 0.0, 0.8),
        ] {
            assert_eq!(Terrain::plane(p).unwrap().ground(), &Ground::Plane(p));
        }
    }

    #[test]
    fn friction_patches_change_the_friction_under_a_point() {
        let mut map = FrictionMap::standard([0.0, 0.0], 1.0, 10, 10).unwrap();
        map.paint_rect(2.0, 2.0, 4.0, 4.0, 5);
        let t = Terrain::flat().with_friction_map(map).unwrap();
        assert_eq!(t.sample(3.0, 3.0).unwrap().friction, Surface::ICE.friction);
        assert_eq!(
            t.sample(7.0, 3.0).unwrap().friction,
            Surface::ASPHALT.friction
        );
    }
}
