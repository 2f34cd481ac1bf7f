//! A triangle mesh as ground: bridges, overhangs, tunnels, walls and banked loops that a
//! heightfield (one height per (x, y)) cannot hold, such as a game level's collision mesh.
//!
//! Each triangle is one-sided: its outward normal follows the right-hand rule of its
//! corners (counter-clockwise seen from outside), and the solid lies behind it, to a
//! depth of `thickness`. A point is inside the mesh when the triangle nearest to it,
//! among those whose prism (the triangle swept along its normal by `thickness` either
//! way) holds the point, has the point behind it; it is pushed out through that
//! triangle. So a closed solid (a box, a slab with top and bottom faces) is inside only
//! between its faces, and an open sheet (a floor, a single-sided deck) is solid under
//! it to `thickness`: leave more clearance than that under an open sheet, or close it.
//!
//! Short casts and point queries (a wheel's, a chassis point's) read a grid over x and y
//! that lists each cell's triangles (`mesh_grid.rs`); longer ones walk a bounding-volume
//! hierarchy of axis-aligned boxes. Both are built once, deterministically (median
//! splits with ties broken by triangle index; cells list their triangles in index
//! order), so every query gives the same bits for the same mesh.

use super::mesh_grid::Grid;
use super::surface::Surface;
use crate::math::{sqrt, Vec3};

/// How far behind a triangle a point still counts as inside it (m) unless set with
/// [`TriangleMesh::with_thickness`]: deeper than a falling car's travel in one step
/// (20 m/s at 1/60 s is 0.33 m), shallower than a bridge's clearance.
pub const DEFAULT_MESH_THICKNESS: f64 = 1.0;

/// Triangles per leaf of the hierarchy, at most.
const LEAF_SIZE: usize = 4;

/// Depth of the traversal stack: a median-split tree of `n` leaves is `log2(n) + 1` deep,
/// so 64 covers any mesh that fits in memory.
const STACK_DEPTH: usize = 64;

/// Barycentric tolerance of the triangle tests (dimensionless), so a ray through an edge
/// or a vertex shared by two triangles is never missed by both.
const EDGE_EPS: f64 = 1e-9;

/// Padding of every box of the hierarchy and of every triangle's bounds in the grid (m),
/// so rounding in a box test never misses a triangle the exact test would hit.
const BOX_PAD: f64 = 1e-6;

/// The most grid cells a query reads before it walks the hierarchy instead.
const GRID_CELLS: usize = 16;

/// The most grid cells [`TriangleMesh::max_height_in`] reads (one number each) before
/// it walks the hierarchy instead: a car's footprint is up to about 30.
const BOUND_CELLS: usize = 64;

/// A triangle whose unit normal's z is below this (steeper than 60 degrees, or facing
/// down) is a wall: the side of a box, kerb or deck, or the underside of a deck. Chassis
/// points faster than 1 m/s near a wall are swept along their step
/// ([`TriangleMesh::swept_penetration`]), since a wall or deck thinner than a step's
/// travel lets a point tested where each step leaves it pass. Ground that faces up
/// more gently (a heightfield's, a ramp's top) is not swept: a point that passes its
/// surface within a step ends inside its prism, and is caught there, as on a
/// heightfield, while the step's travel is under the mesh's thickness.
const WALL_NORMAL_Z: f64 = 0.5;

/// Errors building a triangle mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// No triangle with a non-zero area.
    NoTriangles,
    /// A vertex coordinate is NaN or infinite.
    NonFiniteVertex {
        /// Index of the vertex.
        index: usize,
    },
    /// A triangle names a vertex that does not exist.
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index it names.
        index: u32,
        /// How many vertices there are.
        vertices: usize,
    },
    /// More than `u32::MAX` vertices or triangles.
    TooLarge,
    /// The thickness is not finite and positive.
    BadThickness(f64),
    /// `surfaces` does not give one surface per triangle.
    WrongSurfaceCount {
        /// The number of triangles.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A triangle's surface index is not in the palette.
    BadSurfaceIndex {
        /// Index of the triangle.
        triangle: usize,
        /// The palette index it names.
        index: u8,
    },
    /// The palette is empty, longer than 256, or has a Kf outside [0, 1].
    BadPalette,
}

impl core::fmt::Display for MeshError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MeshError::NoTriangles => write!(f, "mesh: no triangle with a non-zero area"),
            MeshError::NonFiniteVertex { index } => {
                write!(
                    f,
                    "mesh: vertex {index} has a coordinate that is not finite"
                )
            }
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertices,
            } => write!(
                f,
                "mesh: triangle {triangle} names vertex {index}, but there are {vertices} vertices"
            ),
            MeshError::TooLarge => write!(f, "mesh: more than 2^32 - 1 vertices or triangles"),
            MeshError::BadThickness(t) => {
                write!(f, "mesh: thickness {t} m must be finite and > 0")
            }
            MeshError::WrongSurfaceCount { expected, got } => write!(
                f,
                "mesh: {got} surfaces given, one per triangle ({expected}) needed"
            ),
            MeshError::BadSurfaceIndex { triangle, index } => write!(
                f,
                "mesh: triangle {triangle} names surface {index}, which is not in the palette"
            ),
            MeshError::BadPalette => write!(
                f,
                "mesh: the palette needs 1 to 256 surfaces, each with Kf in [0, 1]"
            ),
        }
    }
}

impl std::error::Error for MeshError {}

/// One triangle, with what its tests need.
#[derive(Clone, Copy, Debug)]
struct Tri {
    /// First corner (m, world).
    a: Vec3,
    /// Edges from `a` to the second and third corners (m).
    e1: Vec3,
    e2: Vec3,
    /// Unit outward normal, along `e1 x e2`.
    normal: Vec3,
    /// `e1.e1`, `e1.e2`, `e2.e2` and `1 / (e1.e1 e2.e2 - (e1.e2)^2)` for barycentric
    /// coordinates.
    d00: f64,
    d01: f64,
    d11: f64,
    inv_den: f64,
}

impl Tri {
    /// Whether `p` projects onto the triangle along its normal (with [`EDGE_EPS`]).
    #[inline]
    fn contains(&self, p: Vec3) -> bool {
        let d = p - self.a;
        let (d20, d21) = (d.dot(self.e1), d.dot(self.e2));
        let v = (self.d11 * d20 - self.d01 * d21) * self.inv_den;
        let w = (self.d00 * d21 - self.d01 * d20) * self.inv_den;
        v >= -EDGE_EPS && w >= -EDGE_EPS && v + w <= 1.0 + EDGE_EPS
    }

    /// Signed distance of `p` from the triangle's plane (m, + in front).
    #[inline]
    fn signed_distance(&self, p: Vec3) -> f64 {
        (p - self.a).dot(self.normal)
    }

    fn corners(&self) -> [Vec3; 3] {
        [self.a, self.a + self.e1, self.a + self.e2]
    }
}

/// A box of the hierarchy: 32 bytes, so a node's two children, stored side by side,
/// share one 64-byte cache line and a step of the descent reads one line.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Node {
    /// Bounds of the prisms of the triangles below (each triangle swept by `thickness`
    /// along its normal both ways), rounded outwards to `f32` and padded by
    /// [`BOX_PAD`] (m, world).
    lo: [f32; 3],
    hi: [f32; 3],
    /// Leaf: first triangle. Inner node: index of its first child (the second follows).
    start: u32,
    /// Leaf: triangle count (> 0). Inner node: 0.
    count: u32,
}

impl Node {
    #[inline]
    fn lo(&self) -> Vec3 {
        Vec3::new(self.lo[0] as f64, self.lo[1] as f64, self.lo[2] as f64)
    }
    #[inline]
    fn hi(&self) -> Vec3 {
        Vec3::new(self.hi[0] as f64, self.hi[1] as f64, self.hi[2] as f64)
    }
    /// Whether the box's footprint overlaps `[xmin, xmax] x [ymin, ymax]`.
    #[inline]
    fn overlaps_xy(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> bool {
        f32_rect_overlaps(
            [self.lo[0], self.lo[1]],
            [self.hi[0], self.hi[1]],
            [xmin, ymin, xmax, ymax],
        )
    }
}

/// Whether the `f32` rectangle `lo`..`hi` (x, y) overlaps `[xmin, ymin, xmax, ymax]`.
#[inline]
fn f32_rect_overlaps(lo: [f32; 2], hi: [f32; 2], [xmin, ymin, xmax, ymax]: [f64; 4]) -> bool {
    (lo[0] as f64) <= xmax
        && (hi[0] as f64) >= xmin
        && (lo[1] as f64) <= ymax
        && (hi[1] as f64) >= ymin
}

/// The footprint over x and y of a triangle's prism (padded by [`BOX_PAD`]), rounded
/// outwards to `f32` (m, world).
#[derive(Clone, Copy, Debug)]
struct Footprint {
    lo: [f32; 2],
    hi: [f32; 2],
}

impl Footprint {
    /// Whether it overlaps `[xmin, xmax] x [ymin, ymax]`.
    #[inline]
    fn overlaps(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> bool {
        f32_rect_overlaps(self.lo, self.hi, [xmin, ymin, xmax, ymax])
    }
}

/// The largest `f32` at or below `x` (finite `x`).
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 <= x {
        f
    } else {
        -f32_up(-x)
    }
}

/// The smallest `f32` at or above `x` (finite `x`).
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 >= x {
        return f;
    }
    // One step up from a value below x: towards +inf in the bits' order.
    if f == 0.0 {
        f32::from_bits(1)
    } else if f > 0.0 {
        f32::from_bits(f.to_bits() + 1)
    } else {
        f32::from_bits(f.to_bits() - 1)
    }
}

/// A triangle mesh, its triangles one-sided with the solid behind them.
#[derive(Clone, Debug)]
pub struct TriangleMesh {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    thickness: f64,
    /// The triangles with a non-zero area, in the hierarchy's leaf order.
    tris: Vec<Tri>,
    /// The hierarchy, root first; the children of a node sit side by side.
    nodes: Vec<Node>,
    /// Per node: the highest point of the solid behind its triangles (m, world z), for
    /// [`TriangleMesh::max_height_in`].
    tops: Vec<f64>,
    /// Per triangle (in `tris` order): the top of the solid behind it (m, world z).
    solid_tops: Vec<f64>,
    /// Per triangle (in `tris` order): its prism's footprint, as the grid lists it,
    /// rounded outwards to `f32` (m, world): a 16-byte test that rejects most of a
    /// cell's triangles before their 128 bytes are read.
    feet: Vec<Footprint>,
    /// The triangles (indices into `tris`) by cell over x and y.
    grid: Grid,
    /// Per triangle in `tris` order: its index in [`TriangleMesh::triangles`].
    source: Vec<u32>,
    /// Each triangle's own surface, if given ([`TriangleMesh::with_surfaces`]).
    surfaces: Option<MeshSurfaces>,
}

/// A surface per triangle: `palette[of[k]]` is triangle `k`'s (as given).
#[derive(Clone, Debug, PartialEq)]
struct MeshSurfaces {
    palette: Vec<Surface>,
    of: Vec<u8>,
}

/// Where a cast met a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MeshHit {
    /// Distance along the segment (m), 0 when `at_origin`.
    pub distance: f64,
    /// Unit normal of the triangle met (world).
    pub normal: Vec3,
    /// The segment starts inside the mesh.
    pub at_origin: bool,
    /// Index of the triangle met, in [`TriangleMesh::triangles`].
    pub triangle: u32,
}

impl PartialEq for TriangleMesh {
    /// Meshes are equal when built from the same vertices, triangles and thickness (the
    /// rest is derived from them).
    fn eq(&self, o: &TriangleMesh) -> bool {
        self.vertices == o.vertices
            && self.triangles == o.triangles
            && self.thickness == o.thickness
            && self.surfaces == o.surfaces
    }
}

impl TriangleMesh {
    /// Builds a mesh from vertices (m, world) and triangles (three vertex indices each,
    /// counter-clockwise seen from the side the ground faces), solid to
    /// [`DEFAULT_MESH_THICKNESS`] behind each triangle. Triangles with zero area are
    /// kept in [`TriangleMesh::triangles`] but have no surface.
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<TriangleMesh, MeshError> {
        TriangleMesh::with_thickness(vertices, triangles, DEFAULT_MESH_THICKNESS)
    }

    /// [`TriangleMesh::new`] with the solid `thickness` (m, > 0) behind each triangle.
    pub fn with_thickness(
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        thickness: f64,
    ) -> Result<TriangleMesh, MeshError> {
        if !(thickness.is_finite() && thickness > 0.0) {
            return Err(MeshError::BadThickness(thickness));
        }
        if vertices.len() > u32::MAX as usize || triangles.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteVertex { index });
        }
        let mut tris = Vec::with_capacity(triangles.len());
        let mut given = Vec::with_capacity(triangles.len());
        for (k, t) in triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::IndexOutOfRange {
                    triangle: k,
                    index,
                    vertices: vertices.len(),
                });
            }
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let n = e1.cross(e2);
            let (d00, d01, d11) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
            let den = d00 * d11 - d01 * d01;
            // Zero area (or too small for its barycentric coordinates to be finite).
            let len2 = n.length_squared();
            if !(len2 > 0.0 && den > 0.0 && (1.0 / den).is_finite()) {
                continue;
            }
            tris.push(Tri {
                a,
                e1,
                e2,
                normal: n * (1.0 / sqrt(len2)),
                d00,
                d01,
                d11,
                inv_den: 1.0 / den,
            });
            given.push(k as u32);
        }
        if tris.is_empty() {
            return Err(MeshError::NoTriangles);
        }
        let (order, nodes, tops) = build_hierarchy(&tris, thickness);
        let source = order.iter().map(|&k| given[k as usize]).collect();
        let tris: Vec<Tri> = order.iter().map(|&k| tris[k as usize]).collect();
        let pad = Vec3::splat(BOX_PAD);
        let (bounds, solid_tops): (Vec<(Vec3, Vec3)>, Vec<f64>) = tris
            .iter()
            .map(|t| {
                let (lo, hi, top) = prism_bounds(t, thickness);
                ((lo - pad, hi + pad), top + BOX_PAD)
            })
            .unzip();
        let walls: Vec<bool> = tris.iter().map(|t| t.normal.z < WALL_NORMAL_Z).collect();
        let grid = Grid::build(&bounds, &solid_tops, &walls);
        let feet = bounds
            .iter()
            .map(|(lo, hi)| Footprint {
                lo: [f32_down(lo.x), f32_down(lo.y)],
                hi: [f32_up(hi.x), f32_up(hi.y)],
            })
            .collect();
        Ok(TriangleMesh {
            vertices,
            triangles,
            thickness,
            tris,
            nodes,
            tops,
            solid_tops,
            feet,
            grid,
            source,
            surfaces: None,
        })
    }

    /// Gives each triangle a surface of its own: triangle `k` (as given) is
    /// `palette[surfaces[k]]`, in place of the terrain's friction map (an ice patch on a
    /// bridge, gravel on a ramp). `palette` holds 1 to 256 surfaces, Kf in [0, 1].
    pub fn with_surfaces(
        mut self,
        palette: Vec<Surface>,
        surfaces: Vec<u8>,
    ) -> Result<TriangleMesh, MeshError> {
        if palette.is_empty()
            || palette.len() > 256
            || palette.iter().any(|s| !s.has_valid_friction())
        {
            return Err(MeshError::BadPalette);
        }
        if surfaces.len() != self.triangles.len() {
            return Err(MeshError::WrongSurfaceCount {
                expected: self.triangles.len(),
                got: surfaces.len(),
            });
        }
        if let Some((triangle, &index)) = surfaces
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= palette.len())
        {
            return Err(MeshError::BadSurfaceIndex { triangle, index });
        }
        self.surfaces = Some(MeshSurfaces {
            palette,
            of: surfaces,
        });
        Ok(self)
    }

    /// The palette and each triangle's index into it, if the triangles have surfaces of
    /// their own.
    pub fn surfaces(&self) -> Option<(&[Surface], &[u8])> {
        self.surfaces
            .as_ref()
            .map(|s| (s.palette.as_slice(), s.of.as_slice()))
    }

    /// The surface of triangle `triangle` (as given), if the triangles have their own.
    #[inline]
    pub fn surface_of(&self, triangle: u32) -> Option<Surface> {
        self.surfaces
            .as_ref()
            .map(|s| s.palette[s.of[triangle as usize] as usize])
    }

    /// The mesh of a heightfield's surface: the same two triangles per cell, split along
    /// the same diagonal, so its casts meet the same points (up to rounding). Refused
    /// as [`TriangleMesh::new`] refuses: [`MeshError::TooLarge`] for more than
    /// `u32::MAX` samples, and [`MeshError::NoTriangles`] when no cell's triangles
    /// have an area (and barycentric coordinates) that `f64` can represent, as with
    /// cells of 1e-90 m, which a heightfield accepts. Cells of those sizes that some
    /// triangles survive lose the others, as any mesh loses its zero-area triangles.
    pub fn from_heightfield(hf: &super::Heightfield) -> Result<TriangleMesh, MeshError> {
        let (nx, ny) = (hf.nx(), hf.ny());
        if nx.saturating_mul(ny) > u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        let [ox, oy] = hf.origin();
        let c = hf.cell_size();
        let vertices = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                Vec3::new(
                    ox + i as f64 * c,
                    oy + j as f64 * c,
                    hf.heights()[j * nx + i],
                )
            })
            .collect();
        let mut triangles = Vec::with_capacity(2 * (nx - 1) * (ny - 1));
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let v = |i: usize, j: usize| (j * nx + i) as u32;
                triangles.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                triangles.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
        TriangleMesh::new(vertices, triangles)
    }

    /// The vertices (m, world), as given.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }
    /// The triangles (vertex indices), as given, zero-area ones included.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// How far behind a triangle the solid reaches (m).
    pub fn thickness(&self) -> f64 {
        self.thickness
    }
    /// Triangles with a surface (non-zero area).
    pub fn surface_triangle_count(&self) -> usize {
        self.tris.len()
    }
    /// Highest point of the solid (m, world z): a point above it is outside.
    pub fn top(&self) -> f64 {
        self.tops[0]
    }
    /// Lowest point any query can meet (m, world z).
    pub fn bottom(&self) -> f64 {
        self.nodes[0].lo().z
    }

    /// An upper bound of the solid's height over the world rectangle
    /// `[xmin, xmax] x [ymin, ymax]` (m): never below the top of the solid behind any
    /// triangle whose prism overlaps it. A rectangle of up to 64 grid cells gets the
    /// highest top each of those cells keeps of the triangles it lists (one number per
    /// cell, no triangle read: looser by up to a cell's width, which costs a car's
    /// chassis a few more point queries but saves more); a larger one gets the highest
    /// top of the triangles whose prism's footprint overlaps it, from the hierarchy.
    /// `-inf` where no triangle is near; a NaN bound gives [`TriangleMesh::top`].
    pub fn max_height_in(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> f64 {
        if xmin.is_nan() || ymin.is_nan() || xmax.is_nan() || ymax.is_nan() {
            return self.top();
        }
        let mut best = f64::NEG_INFINITY;
        if self.grid.misses(xmin, ymin, xmax, ymax) {
            return best;
        }
        if let Some([i0, i1, j0, j1]) = self.grid.cells(xmin, ymin, xmax, ymax, BOUND_CELLS) {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    best = best.max(self.grid.top(i, j));
                }
            }
            return best;
        }
        self.max_height_in_tree(xmin, ymin, xmax, ymax)
    }

    /// The highest top of the solid behind every triangle whose prism's footprint (as
    /// the grid lists it: padded by a micrometre, rounded outwards to `f32`) overlaps
    /// the rectangle, by a walk of the hierarchy.
    fn max_height_in_tree(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> f64 {
        let mut best = f64::NEG_INFINITY;
        let mut stack = [0u32; STACK_DEPTH];
        let mut len = 0;
        if self.nodes[0].overlaps_xy(xmin, ymin, xmax, ymax) {
            stack[0] = 0;
            len = 1;
        }
        while len > 0 {
            len -= 1;
            let k = stack[len] as usize;
            let n = &self.nodes[k];
            if self.tops[k] <= best {
                continue;
            }
            if n.count > 0 {
                // Each triangle's own solid, where it overlaps the rectangle: a leaf's
                // box spans its triangles' prisms, wider than most footprints.
                for t in n.start as usize..(n.start + n.count) as usize {
                    let top = self.solid_tops[t];
                    if top > best && self.feet[t].overlaps(xmin, ymin, xmax, ymax) {
                        best = top;
                    }
                }
                continue;
            }
            for c in [n.start, n.start + 1] {
                if self.nodes[c as usize].overlaps_xy(xmin, ymin, xmax, ymax) {
                    stack[len] = c;
                    len += 1;
                }
            }
        }
        best
    }

    /// The first triangle the segment `origin + t dir` (`dir` unit, `0 <= t <= max_dist`)
    /// enters from the front: its distance (m) and unit normal. A segment that starts
    /// behind a triangle's plane does not enter it ([`TriangleMesh::penetration`] says
    /// whether the origin is inside).
    pub fn raycast(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<(f64, Vec3)> {
        self.cast_from(origin, dir, max_dist, false)
            .map(|h| (h.distance, h.normal))
    }

    /// [`TriangleMesh::raycast`], but first, when `check_origin`, whether `origin` is
    /// inside ([`TriangleMesh::penetration`]); then the hit is at the origin (distance 0,
    /// `at_origin`) with the normal of the triangle nearest to it. One walk of the
    /// hierarchy answers both: every box that holds the origin is one the segment enters
    /// at distance 0, so it is visited either way.
    pub(crate) fn cast_from(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        check_origin: bool,
    ) -> Option<MeshHit> {
        let mut best: Option<(f64, u32)> = None;
        // Nearest triangle to the origin whose prism holds it: |signed distance|, signed
        // distance, normal.
        let mut inside: Option<(f64, f64, u32)> = None;
        let end = origin + dir * max_dist;
        let (xmin, xmax) = (origin.x.min(end.x), origin.x.max(end.x));
        let (ymin, ymax) = (origin.y.min(end.y), origin.y.max(end.y));
        if self.grid.misses(xmin, ymin, xmax, ymax) {
            return None;
        }
        if let Some([i0, i1, j0, j1]) = self.grid.cells(xmin, ymin, xmax, ymax, GRID_CELLS) {
            // Every triangle the segment can meet, or whose prism holds the origin, is
            // listed in a cell its footprint overlaps (some in several: the same test
            // twice gives the same answer).
            for j in j0..=j1 {
                for i in i0..=i1 {
                    for &k in self.grid.refs(i, j) {
                        // The segment's box holds the origin and every point it can
                        // hit, so a triangle whose prism's footprint misses it can
                        // neither hold the origin nor be hit.
                        if !self.feet[k as usize].overlaps(xmin, ymin, xmax, ymax) {
                            continue;
                        }
                        self.cast_tri(
                            k,
                            origin,
                            dir,
                            max_dist,
                            check_origin,
                            &mut best,
                            &mut inside,
                        );
                    }
                }
            }
            return self.cast_result(best, inside);
        }
        self.cast_tree(origin, dir, max_dist, check_origin)
    }

    /// [`TriangleMesh::cast_from`] by a walk of the hierarchy (the same hits).
    fn cast_tree(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        check_origin: bool,
    ) -> Option<MeshHit> {
        let inv = Vec3::new(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
        let mut best: Option<(f64, u32)> = None;
        let mut inside: Option<(f64, f64, u32)> = None;
        // Boxes met, with the distance the segment enters each: nearer ones are popped
        // first, and one entered beyond the best hit so far is skipped.
        let mut stack = [(0u32, 0.0f64); STACK_DEPTH];
        let mut len = 0;
        if let Some(t) = segment_enters_box(origin, dir, inv, max_dist, &self.nodes[0]) {
            stack[0] = (0, t);
            len = 1;
        }
        while len > 0 {
            len -= 1;
            let (k, entry) = stack[len];
            let limit = best.map_or(max_dist, |b| b.0);
            if entry > limit {
                continue;
            }
            let n = &self.nodes[k as usize];
            if n.count == 0 {
                let (a, b) = (n.start, n.start + 1);
                let ta = segment_enters_box(origin, dir, inv, limit, &self.nodes[a as usize]);
                let tb = segment_enters_box(origin, dir, inv, limit, &self.nodes[b as usize]);
                match (ta, tb) {
                    (Some(ta), Some(tb)) => {
                        // The farther one below, so the nearer is popped next.
                        let (near, far) = if ta <= tb {
                            ((a, ta), (b, tb))
                        } else {
                            ((b, tb), (a, ta))
                        };
                        stack[len] = far;
                        stack[len + 1] = near;
                        len += 2;
                    }
                    (Some(t), None) => {
                        stack[len] = (a, t);
                        len += 1;
                    }
                    (None, Some(t)) => {
                        stack[len] = (b, t);
                        len += 1;
                    }
                    (None, None) => {}
                }
                continue;
            }
            for k in n.start..n.start + n.count {
                self.cast_tri(
                    k,
                    origin,
                    dir,
                    max_dist,
                    check_origin,
                    &mut best,
                    &mut inside,
                );
            }
        }
        self.cast_result(best, inside)
    }

    /// One triangle's part in [`TriangleMesh::cast_from`]: the nearest entry so far in
    /// `best`, and (when `check_origin`) the nearest triangle whose prism holds the
    /// origin in `inside` (|signed distance|, signed distance, normal).
    #[inline]
    #[allow(clippy::too_many_arguments)] // the walk's state, shared by both walks
    fn cast_tri(
        &self,
        k: u32,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        check_origin: bool,
        best: &mut Option<(f64, u32)>,
        inside: &mut Option<(f64, f64, u32)>,
    ) {
        let tri = &self.tris[k as usize];
        let dn = dir.dot(tri.normal);
        let s0 = tri.signed_distance(origin);
        if check_origin {
            let d = s0.abs();
            if d < self.thickness && inside.is_none_or(|b| d < b.0) && tri.contains(origin) {
                *inside = Some((d, s0, k));
            }
        }
        if !(dn < 0.0) || s0 < 0.0 {
            return;
        }
        let t = s0 / -dn;
        if t > max_dist || best.is_some_and(|b| t >= b.0) {
            return;
        }
        if tri.contains(origin + dir * t) {
            *best = Some((t, k));
        }
    }

    /// Calls `f(corners, normal, triangle)` for every triangle whose prism's box
    /// overlaps the box `lo`..`hi` (m, world): its corners in the world, its unit
    /// outward normal and its index in [`TriangleMesh::triangles`]. A triangle listed in
    /// several of the grid's cells may be called for more than once.
    pub(crate) fn for_each_triangle_in(
        &self,
        lo: Vec3,
        hi: Vec3,
        mut f: impl FnMut([Vec3; 3], Vec3, u32),
    ) {
        if self.tris.is_empty() || self.grid.misses(lo.x, lo.y, hi.x, hi.y) {
            return;
        }
        let mut visit = |k: usize| {
            let t = &self.tris[k];
            f(t.corners(), t.normal, self.source[k]);
        };
        if let Some([i0, i1, j0, j1]) = self.grid.cells(lo.x, lo.y, hi.x, hi.y, GRID_CELLS) {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    for &k in self.grid.refs(i, j) {
                        if self.feet[k as usize].overlaps(lo.x, lo.y, hi.x, hi.y) {
                            visit(k as usize);
                        }
                    }
                }
            }
            return;
        }
        let overlaps = |n: &Node| {
            n.overlaps_xy(lo.x, lo.y, hi.x, hi.y)
                && (n.lo[2] as f64) <= hi.z
                && (n.hi[2] as f64) >= lo.z
        };
        let mut stack = [0u32; STACK_DEPTH];
        let mut len = 0;
        if overlaps(&self.nodes[0]) {
            len = 1;
        }
        while len > 0 {
            len -= 1;
            let n = &self.nodes[stack[len] as usize];
            if n.count > 0 {
                for k in n.start as usize..(n.start + n.count) as usize {
                    if self.feet[k].overlaps(lo.x, lo.y, hi.x, hi.y) {
                        visit(k);
                    }
                }
                continue;
            }
            for c in [n.start, n.start + 1] {
                if overlaps(&self.nodes[c as usize]) {
                    stack[len] = c;
                    len += 1;
                }
            }
        }
    }

    /// One triangle's part in [`TriangleMesh::penetration`]: the nearest triangle whose
    /// prism holds `p` so far in `best` (|signed distance|, signed distance, normal).
    #[inline]
    fn near_tri(&self, k: u32, p: Vec3, best: &mut Option<(f64, f64, u32)>) {
        let tri = &self.tris[k as usize];
        let s = tri.signed_distance(p);
        let d = s.abs();
        if !(d < self.thickness) || best.is_some_and(|b| d >= b.0) {
            return;
        }
        if tri.contains(p) {
            *best = Some((d, s, k));
        }
    }

    /// The memory the mesh takes beyond its vertices and triangles as given (bytes).
    pub fn derived_bytes(&self) -> usize {
        self.tris.len() * (core::mem::size_of::<Tri>() + 8 + core::mem::size_of::<Footprint>())
            + self.nodes.len() * (core::mem::size_of::<Node>() + 8)
            + self.grid.ref_count() * 4
            // Per cell: its highest top, its wall flag, and where its list starts (one
            // more at the end).
            + self.grid.cell_count() * (8 + 1 + 4)
            + 4
            + self.source.len() * 4
            + self.surfaces.as_ref().map_or(0, |s| {
                s.of.len() + s.palette.len() * core::mem::size_of::<Surface>()
            })
    }
}

impl TriangleMesh {
    /// What [`TriangleMesh::cast_from`] found: a hit at the origin when the nearest
    /// triangle whose prism holds it has it behind, else the nearest entry.
    #[inline]
    fn cast_result(
        &self,
        best: Option<(f64, u32)>,
        inside: Option<(f64, f64, u32)>,
    ) -> Option<MeshHit> {
        let hit = |distance: f64, k: u32, at_origin: bool| MeshHit {
            distance,
            normal: self.tris[k as usize].normal,
            at_origin,
            triangle: self.source[k as usize],
        };
        if let Some((_, _, k)) = inside.filter(|b| b.1 < 0.0) {
            return Some(hit(0.0, k, true));
        }
        best.map(|(t, k)| hit(t, k, false))
    }

    /// Whether any triangle is a wall (steeper than 60 degrees, or facing down), which
    /// chassis points are swept against ([`TriangleMesh::swept_penetration`]).
    #[inline]
    pub(crate) fn has_walls(&self) -> bool {
        self.grid.any_wall()
    }

    /// A point of a body around `reference` (the chassis box's centre) moving along the
    /// segment `origin + t dir` (`dir` unit, `0 <= t <= max_dist`) from outside: where
    /// the first triangle it enters from the front ([`TriangleMesh::raycast`]) is a wall
    /// ([`WALL_NORMAL_Z`]), or where the segment's end is outside the mesh again (it
    /// passed through, as through a deck thinner than a step's fall), how far past that
    /// triangle's plane the segment's end lies (m, along the normal) and its unit
    /// normal; but, for a wall, where the end is inside the mesh less deep behind the triangle it
    /// would be pushed out through ([`TriangleMesh::penetration_hit_facing`]), and that
    /// triangle does not face along the path (within 60 degrees of it), that depth and
    /// normal. So an edge clipping a kerb's side just under its top is lifted out
    /// through the top, as a point caught there is, while a path through a wall thinner
    /// than it, whose end lies beyond the wall or behind its far face, is stopped at the
    /// near face.
    pub(crate) fn swept_penetration(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        reference: Vec3,
    ) -> Option<(f64, Vec3)> {
        let end = origin + dir * max_dist;
        if !self.grid.wall_near(
            origin.x.min(end.x),
            origin.y.min(end.y),
            origin.x.max(end.x),
            origin.y.max(end.y),
        ) {
            return None;
        }
        let (t, normal) = self.raycast(origin, dir, max_dist)?;
        let entered = (max_dist - t) * -dir.dot(normal);
        let at_end = self.penetration_hit_facing(end, Some(reference));
        // Ground met first (a face that is not a wall) is left to the contact where the
        // step leaves the point, as on a heightfield, unless the step carries the point
        // out of the mesh again: through a deck thinner than the step's fall.
        if !(normal.z < WALL_NORMAL_Z) {
            return at_end.is_none().then_some((entered, normal));
        }
        match at_end {
            Some((depth, n, _)) if depth < entered && n.dot(dir) < 0.5 => Some((depth, n)),
            _ => Some((entered, normal)),
        }
    }

    /// Whether world point `p` is inside the mesh (see the module doc): its depth behind
    /// the nearest triangle (m, > 0) and that triangle's unit normal.
    pub fn penetration(&self, p: Vec3) -> Option<(f64, Vec3)> {
        self.penetration_hit(p).map(|(d, n, _)| (d, n))
    }

    /// [`TriangleMesh::penetration`], with the index of the triangle (as given).
    pub(crate) fn penetration_hit(&self, p: Vec3) -> Option<(f64, Vec3, u32)> {
        self.penetration_hit_facing(p, None)
    }

    /// [`TriangleMesh::penetration_hit`] of a point of a body around `reference` (the
    /// chassis box's centre; none: the nearest triangle, as `penetration_hit`): where
    /// the point is inside, the nearest triangle whose prism holds it behind among
    /// those with the reference in front of their plane, when there is one. So a
    /// chassis point past the middle of a wall thinner than the mesh's thickness goes
    /// back out through the face its body is on, not on through the far face, which is
    /// nearer. Where the nearest triangle has the reference in front, as a car's on the
    /// ground has, it is the one chosen.
    pub(crate) fn penetration_hit_facing(
        &self,
        p: Vec3,
        reference: Option<Vec3>,
    ) -> Option<(f64, Vec3, u32)> {
        // A point is one cell: every triangle whose prism holds it is listed there.
        if self.grid.misses(p.x, p.y, p.x, p.y) {
            return None;
        }
        let [i, _, j, _] = self.grid.cells(p.x, p.y, p.x, p.y, 1)?;
        // Nearest triangle so far: |signed distance| and the signed distance, index.
        let mut best: Option<(f64, f64, u32)> = None;
        let refs = self.grid.refs(i, j);
        for &k in refs {
            if self.feet[k as usize].overlaps(p.x, p.y, p.x, p.y) {
                self.near_tri(k, p, &mut best);
            }
        }
        let (mut d, _, mut k) = best.filter(|b| b.1 < 0.0)?;
        // Most often the nearest has the reference in front (a car above the ground):
        // it is the one. Else the nearest of those that do, if any.
        if let Some(reference) =
            reference.filter(|&r| !(self.tris[k as usize].signed_distance(r) > 0.0))
        {
            let mut facing: Option<(f64, u32)> = None;
            for &t in refs {
                let tri = &self.tris[t as usize];
                let depth = -tri.signed_distance(p);
                if depth > 0.0
                    && depth < self.thickness
                    && facing.is_none_or(|f| depth < f.0)
                    && self.feet[t as usize].overlaps(p.x, p.y, p.x, p.y)
                    && tri.signed_distance(reference) > 0.0
                    && tri.contains(p)
                {
                    facing = Some((depth, t));
                }
            }
            if let Some(f) = facing {
                (d, k) = f;
            }
        }
        Some((d, self.tris[k as usize].normal, self.source[k as usize]))
    }
}

/// Appends a closed axis-aligned box from corner `lo` to corner `hi` (m, world) to a
/// mesh being built: 8 vertices and 12 triangles, counter-clockwise seen from outside
/// (a deck, a wall, a kerb in code, without a modelling tool).
pub fn append_box(vertices: &mut Vec<Vec3>, triangles: &mut Vec<[u32; 3]>, lo: Vec3, hi: Vec3) {
    let base = vertices.len() as u32;
    for k in 0..8 {
        vertices.push(Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        ));
    }
    // Corner k has bit 0 = +x, bit 1 = +y, bit 2 = +z; each face as two triangles.
    for [a, b, c, d] in [
        [0, 2, 3, 1], // bottom (-z)
        [4, 5, 7, 6], // top (+z)
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ] {
        triangles.push([base + a, base + b, base + c]);
        triangles.push([base + a, base + c, base + d]);
    }
}

/// Where the segment `origin + t dir`, `0 <= t <= limit`, enters the box of `node`
/// (slab test; `inv` is `1 / dir` per axis, infinite where `dir` is 0), or `None` if it
/// misses it.
#[inline]
fn segment_enters_box(origin: Vec3, dir: Vec3, inv: Vec3, limit: f64, node: &Node) -> Option<f64> {
    let (lo, hi) = (node.lo(), node.hi());
    let (mut t0, mut t1) = (0.0f64, limit);
    for (o, d, r, l, h) in [
        (origin.x, dir.x, inv.x, lo.x, hi.x),
        (origin.y, dir.y, inv.y, lo.y, hi.y),
        (origin.z, dir.z, inv.z, lo.z, hi.z),
    ] {
        if d == 0.0 {
            if o < l || o > h {
                return None;
            }
            continue;
        }
        let (a, b) = ((l - o) * r, (h - o) * r);
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        t0 = t0.max(a);
        t1 = t1.min(b);
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}

/// The bounds of a triangle's prism (swept by `thickness` along its normal both ways)
/// and the top of the solid behind it.
fn prism_bounds(tri: &Tri, thickness: f64) -> (Vec3, Vec3, f64) {
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    let mut top = f64::NEG_INFINITY;
    let off = tri.normal * thickness;
    for c in tri.corners() {
        for (p, solid) in [(c + off, false), (c, true), (c - off, true)] {
            lo = Vec3::new(lo.x.min(p.x), lo.y.min(p.y), lo.z.min(p.z));
            hi = Vec3::new(hi.x.max(p.x), hi.y.max(p.y), hi.z.max(p.z));
            if solid {
                top = top.max(p.z);
            }
        }
    }
    (lo, hi, top)
}

/// The hierarchy over `tris`, root first, with each node's solid top, and the leaf
/// order of the triangles (indices into `tris`) that its nodes' ranges refer to.
fn build_hierarchy(tris: &[Tri], thickness: f64) -> (Vec<u32>, Vec<Node>, Vec<f64>) {
    let bounds: Vec<(Vec3, Vec3, f64)> = tris.iter().map(|t| prism_bounds(t, thickness)).collect();
    let mut order: Vec<u32> = (0..tris.len() as u32).collect();
    let cap = 2 * tris.len().div_ceil(LEAF_SIZE) + 1;
    let mut b = Builder {
        bounds: &bounds,
        nodes: Vec::with_capacity(cap),
        tops: Vec::with_capacity(cap),
    };
    b.push_slot();
    b.build(0, &mut order, 0);
    (order, b.nodes, b.tops)
}

/// The hierarchy under construction.
struct Builder<'a> {
    /// Per triangle (in input order): its prism's bounds and its solid top.
    bounds: &'a [(Vec3, Vec3, f64)],
    nodes: Vec<Node>,
    tops: Vec<f64>,
}

impl Builder<'_> {
    /// A node to fill in later.
    fn push_slot(&mut self) {
        self.nodes.push(Node {
            lo: [0.0; 3],
            hi: [0.0; 3],
            start: 0,
            count: 0,
        });
        self.tops.push(f64::NEG_INFINITY);
    }

    fn centre(&self, k: u32) -> Vec3 {
        let (lo, hi, _) = self.bounds[k as usize];
        (lo + hi) * 0.5
    }

    /// Fills node `me` over `order` (which starts at `first` in the whole order), then
    /// its subtree: an inner node's two children go side by side at the end.
    fn build(&mut self, me: usize, order: &mut [u32], first: usize) {
        let (mut lo, mut hi, mut top) = (
            Vec3::splat(f64::INFINITY),
            Vec3::splat(f64::NEG_INFINITY),
            f64::NEG_INFINITY,
        );
        for &k in order.iter() {
            let (l, h, t) = self.bounds[k as usize];
            lo = Vec3::new(lo.x.min(l.x), lo.y.min(l.y), lo.z.min(l.z));
            hi = Vec3::new(hi.x.max(h.x), hi.y.max(h.y), hi.z.max(h.z));
            top = top.max(t);
        }
        let (lo, hi) = (lo - Vec3::splat(BOX_PAD), hi + Vec3::splat(BOX_PAD));
        self.nodes[me] = Node {
            lo: [f32_down(lo.x), f32_down(lo.y), f32_down(lo.z)],
            hi: [f32_up(hi.x), f32_up(hi.y), f32_up(hi.z)],
            start: first as u32,
            count: order.len() as u32,
        };
        self.tops[me] = top + BOX_PAD;
        if order.len() <= LEAF_SIZE {
            // One order inside a leaf, whatever the partition left.
            order.sort_unstable();
            return;
        }
        // Split at the median centre along the axis where the centres spread most; the
        // index breaks ties, so the split is a function of the mesh alone.
        let (mut clo, mut chi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for &k in order.iter() {
            let c = self.centre(k);
            clo = Vec3::new(clo.x.min(c.x), clo.y.min(c.y), clo.z.min(c.z));
            chi = Vec3::new(chi.x.max(c.x), chi.y.max(c.y), chi.z.max(c.z));
        }
        let spread = chi - clo;
        let axis = if spread.x >= spread.y && spread.x >= spread.z {
            0
        } else if spread.y >= spread.z {
            1
        } else {
            2
        };
        let key = |k: u32| self.centre(k).to_array()[axis];
        let mid = order.len() / 2;
        order.select_nth_unstable_by(mid, |&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        let (left, right) = order.split_at_mut(mid);
        let child = self.nodes.len();
        self.push_slot();
        self.push_slot();
        self.nodes[me].start = child as u32;
        self.nodes[me].count = 0;
        self.build(child, left, first);
        self.build(child + 1, right, first + mid);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random sequence in [0, 1) (a 64-bit LCG), so the tests need no crate.
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    fn bumpy() -> TriangleMesh {
        let hf = super::super::Heightfield::from_fn(24, 20, 1.5, [-10.0, -8.0], |x, y| {
            0.8 * crate::math::sin(0.4 * x) * crate::math::cos(0.3 * y)
        })
        .unwrap();
        TriangleMesh::from_heightfield(&hf).unwrap()
    }

    #[test]
    fn the_grid_and_the_hierarchy_find_the_same_hits_as_testing_every_triangle() {
        let mesh = bumpy();
        let mut seed = 7;
        let (mut hits, mut long) = (0, 0);
        for k in 0..2000 {
            let o = Vec3::new(
                -12.0 + 40.0 * lcg(&mut seed),
                -10.0 + 32.0 * lcg(&mut seed),
                -1.0 + 4.0 * lcg(&mut seed),
            );
            let d = Vec3::new(lcg(&mut seed) - 0.5, lcg(&mut seed) - 0.5, -lcg(&mut seed))
                .normalize_or_zero();
            // Every fourth ray long, past the grid's cells, so the hierarchy answers it.
            let len = if k % 4 == 0 { 40.0 } else { 3.0 } * lcg(&mut seed);
            // Brute force: the nearest front-face entry over all triangles.
            let mut brute: Option<(f64, Vec3)> = None;
            for t in &mesh.tris {
                let (dn, s0) = (d.dot(t.normal), t.signed_distance(o));
                if dn < 0.0 && s0 >= 0.0 {
                    let dist = s0 / -dn;
                    if dist <= len && brute.is_none_or(|b| dist < b.0) && t.contains(o + d * dist) {
                        brute = Some((dist, t.normal));
                    }
                }
            }
            let fast = mesh.raycast(o, d, len);
            // Exact: the same triangle tests; only ties between triangles sharing an
            // edge may pick the other triangle, at the same distance. The walk of the
            // hierarchy, asked directly, finds the same.
            assert_eq!(
                fast.map(|h| h.0),
                brute.map(|h| h.0),
                "ray from {o:?} along {d:?}"
            );
            let tree = mesh.cast_tree(o, d, len, false);
            assert_eq!(tree.map(|h| h.distance), brute.map(|h| h.0));
            let e = o + d * len;
            long += usize::from(
                mesh.grid
                    .cells(
                        o.x.min(e.x),
                        o.y.min(e.y),
                        o.x.max(e.x),
                        o.y.max(e.y),
                        GRID_CELLS,
                    )
                    .is_none(),
            );
            hits += usize::from(fast.is_some());
            let pen = mesh.penetration(o);
            let mut near: Option<(f64, f64, Vec3)> = None;
            for t in &mesh.tris {
                let s = t.signed_distance(o);
                if s.abs() < mesh.thickness && near.is_none_or(|b| s.abs() < b.0) && t.contains(o) {
                    near = Some((s.abs(), s, t.normal));
                }
            }
            let near = near.filter(|b| b.1 < 0.0).map(|b| b.0);
            assert_eq!(pen.map(|p| p.0), near, "point {o:?}");
            // The fused walk: inside gives a hit at the origin, else the plain cast.
            for fused in [
                mesh.cast_from(o, d, len, true),
                mesh.cast_tree(o, d, len, true),
            ] {
                match pen {
                    Some(_) => assert!(fused.is_some_and(|h| h.at_origin && h.distance == 0.0)),
                    None => assert_eq!(fused.map(|h| h.distance), fast.map(|h| h.0)),
                }
            }
            // The bound over a rectangle around the ray: the hierarchy's is every
            // overlapping triangle's highest top, and none whose prism (unpadded, in
            // f64) overlaps is above it; the grid's is no lower, and is the highest top
            // its cells list.
            let (x0, y0) = (o.x.min(e.x), o.y.min(e.y));
            let (x1, y1) = (o.x.max(e.x), o.y.max(e.y));
            let top_of = |keep: &dyn Fn(usize) -> bool| {
                (0..mesh.tris.len())
                    .filter(|&t| keep(t))
                    .map(|t| mesh.solid_tops[t])
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let brute_top = top_of(&|t| mesh.feet[t].overlaps(x0, y0, x1, y1));
            assert_eq!(mesh.max_height_in_tree(x0, y0, x1, y1), brute_top);
            let bound = mesh.max_height_in(x0, y0, x1, y1);
            assert!(bound >= brute_top, "{bound} under {brute_top}");
            let cells = mesh.grid.cells(x0, y0, x1, y1, BOUND_CELLS);
            if let (false, Some([i0, i1, j0, j1])) = (mesh.grid.misses(x0, y0, x1, y1), cells) {
                let listed = (j0..=j1)
                    .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
                    .flat_map(|(i, j)| mesh.grid.refs(i, j))
                    .map(|&t| mesh.solid_tops[t as usize])
                    .fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(bound, listed);
            }
            let exact_top = top_of(&|t| {
                let (lo, hi, _) = prism_bounds(&mesh.tris[t], mesh.thickness);
                lo.x <= x1 && hi.x >= x0 && lo.y <= y1 && hi.y >= y0
            });
            assert!(brute_top >= exact_top);
        }
        assert!(hits > 200, "the rays must test something: {hits} hits");
        assert!(
            long > 100,
            "and the hierarchy must answer some: {long} long rays"
        );
    }

    #[test]
    fn box_bounds_round_outwards_to_f32() {
        let mut seed = 3;
        for k in 0..100_000 {
            let x = match k % 4 {
                0 => (lcg(&mut seed) - 0.5) * 1e4,
                1 => (lcg(&mut seed) - 0.5) * 1e-30,
                2 => -(k as f64) * 0.1,
                _ => k as f64 * 1.0e-7,
            };
            let (lo, hi) = (f32_down(x), f32_up(x));
            assert!(lo as f64 <= x && x <= hi as f64, "{x}: [{lo}, {hi}]");
            // Tight: one f32 step apart at most (an ulp of x, or the smallest
            // subnormal near zero).
            let ulp = (f32::EPSILON as f64 * x.abs()).max(1.5e-45);
            assert!((hi as f64 - lo as f64) <= ulp, "{x}: [{lo}, {hi}]");
        }
    }

    #[test]
    fn a_closed_slab_is_inside_only_between_its_faces() {
        // A 4 m x 4 m slab 0.3 m thick (z from 2.0 to 2.3), thinner than the mesh's
        // thickness of 1 m: the nearest face decides, so above and below are outside.
        let (x0, x1, y0, y1, z0, z1) = (-2.0, 2.0, -2.0, 2.0, 2.0, 2.3);
        let v = vec![
            Vec3::new(x0, y0, z1),
            Vec3::new(x1, y0, z1),
            Vec3::new(x1, y1, z1),
            Vec3::new(x0, y1, z1),
            Vec3::new(x0, y0, z0),
            Vec3::new(x1, y0, z0),
            Vec3::new(x1, y1, z0),
            Vec3::new(x0, y1, z0),
        ];
        // Top faces up, bottom faces down.
        let t = vec![[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]];
        let m = TriangleMesh::new(v, t).unwrap();
        let (depth, n) = m.penetration(Vec3::new(0.5, 0.5, 2.25)).unwrap();
        assert!((depth - 0.05).abs() < 1e-12 && n == Vec3::Z);
        let (depth, n) = m.penetration(Vec3::new(0.5, 0.5, 2.05)).unwrap();
        assert!((depth - 0.05).abs() < 1e-12 && n == -Vec3::Z);
        assert!(m.penetration(Vec3::new(0.5, 0.5, 1.8)).is_none());
        assert!(m.penetration(Vec3::new(0.5, 0.5, 2.5)).is_none());
        // From below, a cast meets the bottom face; from above, the top.
        let (t_up, n_up) = m.raycast(Vec3::new(0.0, 0.0, 1.0), Vec3::Z, 5.0).unwrap();
        assert!((t_up - 1.0).abs() < 1e-12 && n_up == -Vec3::Z);
        let (t_dn, n_dn) = m.raycast(Vec3::new(0.0, 0.0, 3.0), -Vec3::Z, 5.0).unwrap();
        assert!((t_dn - 0.7).abs() < 1e-12 && n_dn == Vec3::Z);
        // The bound of the solid is loose but safe: behind the bottom face (above it) the
        // prism reaches 1 m, where the top face is nearer.
        assert!((m.top() - 3.0).abs() < 2e-6);
    }

    #[test]
    fn bad_meshes_are_refused_with_the_reason() {
        let v = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        assert_eq!(
            TriangleMesh::new(v.clone(), vec![[0, 1, 3]]),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3,
                vertices: 3
            })
        );
        assert_eq!(
            TriangleMesh::new(
                vec![Vec3::ZERO, Vec3::X, Vec3::new(f64::NAN, 0.0, 0.0)],
                vec![]
            ),
            Err(MeshError::NonFiniteVertex { index: 2 })
        );
        assert_eq!(
            TriangleMesh::new(v.clone(), vec![[0, 1, 1]]),
            Err(MeshError::NoTriangles)
        );
        assert_eq!(
            TriangleMesh::with_thickness(v.clone(), vec![[0, 1, 2]], 0.0),
            Err(MeshError::BadThickness(0.0))
        );
        let m = TriangleMesh::new(v, vec![[0, 1, 1], [0, 1, 2]]).unwrap();
        assert_eq!((m.triangles().len(), m.surface_triangle_count()), (2, 1));
        let ice = || vec![Surface::ICE];
        assert_eq!(
            m.clone().with_surfaces(ice(), vec![0]),
            Err(MeshError::WrongSurfaceCount {
                expected: 2,
                got: 1
            })
        );
        assert_eq!(
            m.clone().with_surfaces(ice(), vec![0, 1]),
            Err(MeshError::BadSurfaceIndex {
                triangle: 1,
                index: 1
            })
        );
        let bad = Surface {
            name: "custom",
            friction: 1.5,
        };
        assert_eq!(
            m.clone().with_surfaces(vec![bad], vec![0, 0]),
            Err(MeshError::BadPalette)
        );
        assert_eq!(
            m.with_surfaces(vec![], vec![0, 0]),
            Err(MeshError::BadPalette)
        );
    }

    #[test]
    fn a_heightfield_of_cells_too_small_for_a_triangle_area_gives_a_mesh_error_not_a_panic() {
        let hf = super::super::Heightfield::new(2, 2, 1e-90, [0.0, 0.0], vec![0.0; 4]).unwrap();
        assert_eq!(
            TriangleMesh::from_heightfield(&hf),
            Err(MeshError::NoTriangles)
        );
        // A grid of ordinary cells still gives its two triangles per cell.
        let hf = super::super::Heightfield::new(3, 2, 1e-3, [0.0, 0.0], vec![0.0; 6]).unwrap();
        let m = TriangleMesh::from_heightfield(&hf).unwrap();
        assert_eq!(m.triangles().len(), 4);
    }
}
