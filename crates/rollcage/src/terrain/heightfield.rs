//! A regular-grid heightfield, two triangles per cell.
//!
//! The surface is the piecewise-linear interpolation of the samples: each cell
//! (i, j)-(i+1, j+1) is split along its diagonal from (i, j) to (i+1, j+1). Neighbouring
//! triangles share their edges exactly, so the height is continuous everywhere (no bumps
//! at cell seams), and the normal of each triangle is exact (not a finite difference).

use crate::math::{sqrt, Vec3};

/// Errors building a heightfield.
#[derive(Clone, Debug, PartialEq)]
pub enum HeightfieldError {
    /// Fewer than 2 samples along an axis.
    TooSmall,
    /// `heights.len()` is not `nx * ny`.
    WrongSampleCount {
        /// nx * ny.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A sample is NaN or infinite.
    NonFiniteHeight {
        /// Index of the sample (row-major, x fastest).
        index: usize,
    },
    /// Cell size not finite or below `f64::MIN_POSITIVE` (about 2.2e-308 m, so its
    /// reciprocal is finite), or origin not finite.
    BadGrid,
    /// `nx * ny` samples do not fit in memory's address range (`nx * ny` overflows
    /// `usize`, or their storage would pass `isize::MAX` bytes).
    TooLarge {
        /// Samples along x.
        nx: usize,
        /// Samples along y.
        ny: usize,
    },
}

impl core::fmt::Display for HeightfieldError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            HeightfieldError::TooSmall => write!(f, "heightfield: needs at least 2x2 samples"),
            HeightfieldError::WrongSampleCount { expected, got } => {
                write!(
                    f,
                    "heightfield: expected {expected} samples (nx*ny), got {got}"
                )
            }
            HeightfieldError::NonFiniteHeight { index } => {
                write!(f, "heightfield: sample {index} is not a finite number")
            }
            HeightfieldError::BadGrid => {
                write!(
                    f,
                    "heightfield: cell size must be finite and >= 2.2e-308 m (f64::MIN_POSITIVE), origin finite"
                )
            }
            HeightfieldError::TooLarge { nx, ny } => {
                write!(
                    f,
                    "heightfield: {nx} x {ny} samples are more than memory can address"
                )
            }
        }
    }
}

impl std::error::Error for HeightfieldError {}

/// Heights sampled on a regular grid over the world XY plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    nx: usize,
    ny: usize,
    cell_size: f64,
    /// `1 / cell_size`: cell coordinates and slopes multiply by it instead of dividing.
    inv_cell: f64,
    /// Largest cell coordinate on the grid, `nx - 1` and `ny - 1`, as floats.
    max_uv: [f64; 2],
    /// Largest cell index, `nx - 2` and `ny - 2`, as floats.
    max_cell: [f64; 2],
    /// World (x, y) of the far corner, `origin + extent`.
    far: [f64; 2],
    origin: [f64; 2],
    heights: Vec<f64>,
    min_height: f64,
    max_height: f64,
}

/// A grid index as a float: the same value as `i as f64` for any index a grid can
/// hold, in one signed conversion instead of the unsigned one.
#[inline(always)]
fn index_f64(i: usize) -> f64 {
    i as i64 as f64
}

/// Which of a cell's two triangles (the discriminant indexes [`Heightfield::cell_facets`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Half {
    /// Below the diagonal (u >= v): corners (0,0), (1,0), (1,1).
    Lower = 0,
    /// Above the diagonal (v > u): corners (0,0), (1,1), (0,1).
    Upper = 1,
}

/// Where a segment cast met a heightfield.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SegmentHit {
    /// Distance along the segment (m), 0 when `at_origin`.
    pub distance: f64,
    /// Unit normal of the triangle met (world).
    pub normal: Vec3,
    /// The segment starts below the surface.
    pub at_origin: bool,
}

/// A triangle's plane written as `z = z0 + gx * (x - x0) + gy * (y - y0)`.
#[derive(Clone, Copy, Debug)]
struct Facet {
    x0: f64,
    y0: f64,
    z0: f64,
    gx: f64,
    gy: f64,
}

impl Facet {
    #[inline]
    fn height(&self, x: f64, y: f64) -> f64 {
        self.z0 + self.gx * (x - self.x0) + self.gy * (y - self.y0)
    }
    #[inline]
    fn normal(&self) -> Vec3 {
        let inv = 1.0 / sqrt(self.gx * self.gx + self.gy * self.gy + 1.0);
        Vec3::new(-self.gx * inv, -self.gy * inv, inv)
    }
}

/// The ground under one point of a heightfield.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundSample {
    /// Surface height (m, world z).
    pub height: f64,
    /// Unit outward normal of the triangle under the point (world frame).
    pub normal: Vec3,
}

impl Heightfield {
    /// Builds a heightfield from `nx * ny` samples in metres, row-major with x fastest:
    /// sample `heights[j * nx + i]` sits at world
    /// `(origin[0] + i * cell_size, origin[1] + j * cell_size)`. Refused: fewer than 2
    /// samples along an axis, a cell size that is not finite or is below
    /// `f64::MIN_POSITIVE` (so `1 / cell_size` is finite) or an origin that is not
    /// finite, `nx * ny` overflowing `usize` ([`HeightfieldError::TooLarge`]),
    /// a sample count other than `nx * ny`, and a sample that is not finite.
    pub fn new(
        nx: usize,
        ny: usize,
        cell_size: f64,
        origin: [f64; 2],
        heights: Vec<f64>,
    ) -> Result<Heightfield, HeightfieldError> {
        if nx < 2 || ny < 2 {
            return Err(HeightfieldError::TooSmall);
        }
        if !(cell_size >= f64::MIN_POSITIVE && cell_size.is_finite())
            || !origin[0].is_finite()
            || !origin[1].is_finite()
        {
            return Err(HeightfieldError::BadGrid);
        }
        let expected = nx
            .checked_mul(ny)
            .ok_or(HeightfieldError::TooLarge { nx, ny })?;
        if heights.len() != expected {
            return Err(HeightfieldError::WrongSampleCount {
                expected,
                got: heights.len(),
            });
        }
        if let Some(index) = heights.iter().position(|h| !h.is_finite()) {
            return Err(HeightfieldError::NonFiniteHeight { index });
        }
        let min_height = heights.iter().copied().fold(f64::INFINITY, f64::min);
        let max_height = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(Heightfield {
            nx,
            ny,
            cell_size,
            inv_cell: 1.0 / cell_size,
            max_uv: [(nx - 1) as f64, (ny - 1) as f64],
            max_cell: [(nx - 2) as f64, (ny - 2) as f64],
            far: [
                origin[0] + (nx - 1) as f64 * cell_size,
                origin[1] + (ny - 1) as f64 * cell_size,
            ],
            origin,
            heights,
            min_height,
            max_height,
        })
    }

    /// Builds a heightfield by sampling `f(x, y)` (world metres) at every grid point.
    /// Refused as [`Heightfield::new`] refuses; a grid whose samples cannot be
    /// allocated is [`HeightfieldError::TooLarge`], and a grid too small is refused
    /// before `f` is called.
    pub fn from_fn(
        nx: usize,
        ny: usize,
        cell_size: f64,
        origin: [f64; 2],
        f: impl Fn(f64, f64) -> f64,
    ) -> Result<Heightfield, HeightfieldError> {
        if nx < 2 || ny < 2 {
            return Err(HeightfieldError::TooSmall);
        }
        let too_large = HeightfieldError::TooLarge { nx, ny };
        let n = nx.checked_mul(ny).ok_or(too_large.clone())?;
        let mut heights = Vec::new();
        heights.try_reserve_exact(n).map_err(|_| too_large)?;
        for j in 0..ny {
            for i in 0..nx {
                heights.push(f(
                    origin[0] + i as f64 * cell_size,
                    origin[1] + j as f64 * cell_size,
                ));
            }
        }
        Heightfield::new(nx, ny, cell_size, origin, heights)
    }

    /// Samples along x.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Samples along y.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Grid spacing (m).
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }
    /// World (x, y) of sample (0, 0) (m).
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }
    /// The samples (m), row-major with x fastest.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }
    /// Lowest sample (m).
    pub fn min_height(&self) -> f64 {
        self.min_height
    }
    /// Highest sample (m).
    pub fn max_height(&self) -> f64 {
        self.max_height
    }
    /// World extent along x and y (m): `(nx - 1) * cell_size`, `(ny - 1) * cell_size`.
    pub fn extent(&self) -> [f64; 2] {
        [
            (self.nx - 1) as f64 * self.cell_size,
            (self.ny - 1) as f64 * self.cell_size,
        ]
    }

    #[inline]
    fn h(&self, i: usize, j: usize) -> f64 {
        self.heights[j * self.nx + i]
    }

    /// The facet of cell (i, j), half `half`.
    #[inline]
    fn facet(&self, i: usize, j: usize, half: Half) -> Facet {
        let r = self.inv_cell;
        let x0 = self.origin[0] + index_f64(i) * self.cell_size;
        let y0 = self.origin[1] + index_f64(j) * self.cell_size;
        let h00 = self.h(i, j);
        let h11 = self.h(i + 1, j + 1);
        let (gx, gy) = match half {
            Half::Lower => {
                let h10 = self.h(i + 1, j);
                ((h10 - h00) * r, (h11 - h10) * r)
            }
            Half::Upper => {
                let h01 = self.h(i, j + 1);
                ((h11 - h01) * r, (h01 - h00) * r)
            }
        };
        Facet {
            x0,
            y0,
            z0: h00,
            gx,
            gy,
        }
    }

    /// Both facets of cell (i, j), lower then upper (the corners loaded once).
    #[inline]
    fn cell_facets(&self, i: usize, j: usize) -> [Facet; 2] {
        let c = self.cell_size;
        let r = self.inv_cell;
        let x0 = self.origin[0] + index_f64(i) * c;
        let y0 = self.origin[1] + index_f64(j) * c;
        let k = j * self.nx + i;
        let row = &self.heights[k..k + self.nx + 2];
        let (h00, h10) = (row[0], row[1]);
        let (h01, h11) = (row[self.nx], row[self.nx + 1]);
        let facet = |gx: f64, gy: f64| Facet {
            x0,
            y0,
            z0: h00,
            gx,
            gy,
        };
        [
            facet((h10 - h00) * r, (h11 - h10) * r),
            facet((h11 - h01) * r, (h01 - h00) * r),
        ]
    }

    /// The cell index along `axis` (0: x, 1: y) of world coordinate `x`, clamped to the
    /// grid. For a cell coordinate >= 0 truncation is floor (and avoids a software floor
    /// call); below 0 (or NaN) it is cell 0.
    #[inline]
    fn clamped_cell(&self, x: f64, axis: usize) -> usize {
        let u = (x - self.origin[axis]) * self.inv_cell;
        if u >= 0.0 {
            u.min(self.max_cell[axis]) as i64 as usize
        } else {
            0
        }
    }

    /// Cell indices and local coordinates of (x, y), or `None` outside the grid.
    #[inline]
    fn locate(&self, x: f64, y: f64) -> Option<(usize, usize, Half)> {
        let u = (x - self.origin[0]) * self.inv_cell;
        let v = (y - self.origin[1]) * self.inv_cell;
        let [maxu, maxv] = self.max_uv;
        if !(u >= 0.0 && v >= 0.0 && u <= maxu && v <= maxv) {
            return None;
        }
        // Same as truncating and clamping to `n - 2`, for 0 <= u <= n - 1.
        let i = u.min(self.max_cell[0]) as i64 as usize;
        let j = v.min(self.max_cell[1]) as i64 as usize;
        let (fu, fv) = (u - index_f64(i), v - index_f64(j));
        Some((i, j, if fu >= fv { Half::Lower } else { Half::Upper }))
    }

    /// Height and exact triangle normal under world (x, y), or `None` outside the grid.
    #[inline]
    pub fn sample(&self, x: f64, y: f64) -> Option<GroundSample> {
        let (i, j, half) = self.locate(x, y)?;
        let f = self.facet(i, j, half);
        Some(GroundSample {
            height: f.height(x, y),
            normal: f.normal(),
        })
    }

    /// Height under world (x, y) (m), or `None` outside the grid. The same bits as
    /// `sample(x, y).height`, without computing the normal.
    #[inline]
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        let (i, j, half) = self.locate(x, y)?;
        Some(self.facet(i, j, half).height(x, y))
    }

    /// Height and normal under world (x, y) when the surface there is above `z`
    /// (`height - z > 0`), else `None`; the normal is only computed in that case.
    /// Same bits as [`Heightfield::sample`].
    #[inline]
    pub fn sample_if_above(&self, x: f64, y: f64, z: f64) -> Option<GroundSample> {
        let (i, j, half) = self.locate(x, y)?;
        let f = self.facet(i, j, half);
        let height = f.height(x, y);
        (height - z > 0.0).then(|| GroundSample {
            height,
            normal: f.normal(),
        })
    }

    /// An upper bound of the surface height over the world rectangle
    /// `[xmin, xmax] x [ymin, ymax]` (m): the highest sample of every cell the rectangle
    /// touches (the surface is piecewise linear, so it never rises above its cell's
    /// corners). `-inf` when the rectangle misses the grid. Exact up to the rounding of
    /// one multiplication at the rectangle's edges (a sliver of about 1e-13 cells), so
    /// callers add a small margin.
    pub fn max_height_in(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> f64 {
        let r = self.inv_cell;
        let [maxu, maxv] = self.max_uv;
        let u0 = (xmin - self.origin[0]) * r;
        let u1 = (xmax - self.origin[0]) * r;
        let v0 = (ymin - self.origin[1]) * r;
        let v1 = (ymax - self.origin[1]) * r;
        // NaN-safe: a NaN bound fails these and gives the whole-grid maximum.
        if !(u1 >= 0.0 && v1 >= 0.0 && u0 <= maxu && v0 <= maxv) {
            return if u0.is_nan() || u1.is_nan() || v0.is_nan() || v1.is_nan() {
                self.max_height
            } else {
                f64::NEG_INFINITY
            };
        }
        // Sample columns floor(u0) ..= floor(u1) + 1 (one more than ceil(u1) when u1 is
        // whole: still a bound, and truncation of a non-negative value is floor, without
        // a software floor call). The +-1 ulp of the multiplication by 1 / cell_size
        // can drop a sliver of at most that width at an edge, whose height the callers'
        // 1 mm margin covers.
        let (i0, i1) = (
            u0.max(0.0) as i64 as usize,
            (u1.min(maxu) as i64 as usize + 1).min(self.nx - 1),
        );
        let (j0, j1) = (
            v0.max(0.0) as i64 as usize,
            (v1.min(maxv) as i64 as usize + 1).min(self.ny - 1),
        );
        let mut m = f64::NEG_INFINITY;
        for j in j0..=j1 {
            for &h in &self.heights[j * self.nx + i0..=j * self.nx + i1] {
                m = m.max(h);
            }
        }
        m
    }

    /// Exact intersection of the segment `origin + t * dir`, `0 <= t <= max_dist`
    /// (`dir` a unit vector), with the surface, entering it from above. Returns the
    /// distance `t` and the normal of the triangle hit. Every cell whose footprint
    /// overlaps the segment's is tested, so the cast is exact on slopes and across
    /// seams (a suspension cast spans one to four cells).
    pub fn raycast(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<(f64, Vec3)> {
        self.raycast_reusing(origin, dir, max_dist, None)
    }

    /// [`Heightfield::raycast`], but first: when `check_origin`, whether `origin` is
    /// below the surface, as [`Heightfield::sample_if_above`] decides it; then the hit
    /// is at the origin itself (`at_origin` true, distance 0) with that facet's normal.
    /// The origin's cell is located once for both questions: the same bits as the two
    /// calls one after the other.
    #[inline]
    pub(crate) fn cast_from(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        check_origin: bool,
    ) -> Option<SegmentHit> {
        let mut known = None;
        if check_origin {
            if let Some((i, j, half)) = self.locate(origin.x, origin.y) {
                let facets = self.cell_facets(i, j);
                let f = facets[half as usize];
                if f.height(origin.x, origin.y) - origin.z > 0.0 {
                    return Some(SegmentHit {
                        distance: 0.0,
                        normal: f.normal(),
                        at_origin: true,
                    });
                }
                known = Some((i, j, facets));
            }
        }
        self.raycast_reusing(origin, dir, max_dist, known)
            .map(|(distance, normal)| SegmentHit {
                distance,
                normal,
                at_origin: false,
            })
    }

    /// The cast, with the facets of one cell already computed (`known`).
    #[inline]
    fn raycast_reusing(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        known: Option<(usize, usize, [Facet; 2])>,
    ) -> Option<(f64, Vec3)> {
        let end = origin + dir * max_dist;
        if origin.z.min(end.z) > self.max_height {
            return None;
        }
        let (xmin, xmax) = (origin.x.min(end.x), origin.x.max(end.x));
        let (ymin, ymax) = (origin.y.min(end.y), origin.y.max(end.y));
        let (ox, oy) = (self.origin[0], self.origin[1]);
        if xmax < ox || ymax < oy || xmin > self.far[0] || ymin > self.far[1] {
            return None;
        }
        let i0 = self.clamped_cell(xmin, 0);
        let i1 = self.clamped_cell(xmax, 0);
        let j0 = self.clamped_cell(ymin, 1);
        let j1 = self.clamped_cell(ymax, 1);
        // Best hit so far: distance (infinite while none) and its facet's normal, taken
        // only once the search is over.
        let mut best_t = f64::INFINITY;
        let mut best_f: Option<Facet> = None;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let facets = match known {
                    Some((ki, kj, f)) if ki == i && kj == j => f,
                    _ => self.cell_facets(i, j),
                };
                self.cast_cell(
                    i,
                    j,
                    &facets,
                    origin,
                    dir,
                    max_dist,
                    &mut best_t,
                    &mut best_f,
                );
            }
        }
        best_f.map(|f| (best_t, f.normal()))
    }

    /// Both facets of cell (i, j) against the segment `origin + t dir`, `0 <= t <=
    /// max_dist`: where the segment passes down through one inside the cell nearer than
    /// `best_t`, that distance and facet become the best.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn cast_cell(
        &self,
        i: usize,
        j: usize,
        facets: &[Facet; 2],
        origin: Vec3,
        dir: Vec3,
        max_dist: f64,
        best_t: &mut f64,
        best_f: &mut Option<Facet>,
    ) {
        for (f, half) in facets.iter().zip([Half::Lower, Half::Upper]) {
            // Height of the ray above the facet's plane: g(t) = g0 + t * gd.
            let g0 = origin.z - f.height(origin.x, origin.y);
            let gd = dir.z - f.gx * dir.x - f.gy * dir.y;
            if g0 < 0.0 || gd >= 0.0 {
                continue;
            }
            let t = -g0 / gd;
            if t > max_dist || t >= *best_t {
                continue;
            }
            let p = origin + dir * t;
            if self.facet_contains(i, j, half, p.x, p.y) {
                *best_t = t;
                *best_f = Some(*f);
            }
        }
    }

    /// [`Heightfield::raycast`] for long segments (a sensor's ray, not a wheel's cast):
    /// the cells under the segment in the order it crosses them, stopping at the first
    /// that holds a hit, instead of every cell of its bounding box (the number of cells
    /// grows with the length, not its square). Each cell's facets are tested as
    /// `raycast` tests them, so the hit is the same facet and distance, but where the
    /// segment runs within rounding of a cell corner (`tests/rangefinder.rs` compares
    /// the two on random rays). The origin is not tested for being below the surface.
    pub(crate) fn walk_cast(&self, origin: Vec3, dir: Vec3, max_dist: f64) -> Option<(f64, Vec3)> {
        let end = origin + dir * max_dist;
        if origin.z.min(end.z) > self.max_height {
            return None;
        }
        // The part of the segment over the grid: [t0, t1].
        let (mut t0, mut t1) = (0.0f64, max_dist);
        for (axis, (o, d)) in [(origin.x, dir.x), (origin.y, dir.y)]
            .into_iter()
            .enumerate()
        {
            let (lo, hi) = (self.origin[axis], self.far[axis]);
            if d == 0.0 {
                if !(o >= lo && o <= hi) {
                    return None;
                }
            } else {
                let (a, b) = ((lo - o) / d, (hi - o) / d);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        if !(t0 <= t1) {
            return None;
        }
        let entry = origin + dir * t0;
        let (mut i, mut j) = (self.clamped_cell(entry.x, 0), self.clamped_cell(entry.y, 1));
        let c = self.cell_size;
        // Per axis: the cell step, the distance along the ray at which it crosses the
        // cell's next boundary, and the distance between two boundaries.
        let axis = |o: f64, d: f64, k: usize, grid: f64| -> (i64, f64, f64) {
            if d > 0.0 {
                (1, (grid + index_f64(k + 1) * c - o) / d, c / d)
            } else if d < 0.0 {
                (-1, (grid + index_f64(k) * c - o) / d, -c / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (si, mut next_x, dx) = axis(origin.x, dir.x, i, self.origin[0]);
        let (sj, mut next_y, dy) = axis(origin.y, dir.y, j, self.origin[1]);
        let [max_i, max_j] = self.max_cell.map(|m| m as usize);
        let mut best_t = f64::INFINITY;
        let mut best_f: Option<Facet> = None;
        let mut enter = t0;
        loop {
            // Where the ray leaves this cell: a hit before it is the nearest there is.
            let exit = next_x.min(next_y);
            // A cell the ray stays above (1 mm clear of its highest corner, past the
            // facet test's tolerance at the cell's edges) holds no hit.
            let k = j * self.nx + i;
            let top = self.heights[k]
                .max(self.heights[k + 1])
                .max(self.heights[k + self.nx])
                .max(self.heights[k + self.nx + 1]);
            let low = (origin.z + dir.z * enter).min(origin.z + dir.z * exit.min(t1));
            if !(low > top + 1e-3) {
                let facets = self.cell_facets(i, j);
                let (best_t, best_f) = (&mut best_t, &mut best_f);
                self.cast_cell(i, j, &facets, origin, dir, max_dist, best_t, best_f);
            }
            if best_t < exit || exit > t1 {
                break;
            }
            enter = exit;
            if next_x <= next_y {
                next_x += dx;
                match i.checked_add_signed(si as isize) {
                    Some(n) if n <= max_i => i = n,
                    _ => break,
                }
            } else {
                next_y += dy;
                match j.checked_add_signed(sj as isize) {
                    Some(n) if n <= max_j => j = n,
                    _ => break,
                }
            }
        }
        best_f.map(|f| (best_t, f.normal()))
    }

    /// Calls `f(corners, normal)` for both triangles of every cell whose footprint
    /// overlaps the box `lo`..`hi` (m, world) and whose highest corner is not below
    /// `lo.z`: the corners in the world (counter-clockwise seen from above) and the
    /// facet's unit normal, the one [`Heightfield::raycast`] gives.
    pub(crate) fn for_each_triangle_in(
        &self,
        lo: Vec3,
        hi: Vec3,
        mut f: impl FnMut([Vec3; 3], Vec3),
    ) {
        if lo.z > self.max_height
            || hi.x < self.origin[0]
            || hi.y < self.origin[1]
            || lo.x > self.far[0]
            || lo.y > self.far[1]
        {
            return;
        }
        let (i0, i1) = (self.clamped_cell(lo.x, 0), self.clamped_cell(hi.x, 0));
        let (j0, j1) = (self.clamped_cell(lo.y, 1), self.clamped_cell(hi.y, 1));
        for j in j0..=j1 {
            for i in i0..=i1 {
                let (h00, h10) = (self.h(i, j), self.h(i + 1, j));
                let (h01, h11) = (self.h(i, j + 1), self.h(i + 1, j + 1));
                if h00.max(h10).max(h01).max(h11) < lo.z {
                    continue;
                }
                let x0 = self.origin[0] + index_f64(i) * self.cell_size;
                let y0 = self.origin[1] + index_f64(j) * self.cell_size;
                let x1 = self.origin[0] + index_f64(i + 1) * self.cell_size;
                let y1 = self.origin[1] + index_f64(j + 1) * self.cell_size;
                let [lower, upper] = self.cell_facets(i, j);
                let (c00, c11) = (Vec3::new(x0, y0, h00), Vec3::new(x1, y1, h11));
                f([c00, Vec3::new(x1, y0, h10), c11], lower.normal());
                f([c00, c11, Vec3::new(x0, y1, h01)], upper.normal());
            }
        }
    }

    /// Whether (x, y) lies on triangle `half` of cell (i, j), with a tolerance of 1e-9
    /// cells so a ray through an edge is never missed by both neighbours.
    #[inline]
    fn facet_contains(&self, i: usize, j: usize, half: Half, x: f64, y: f64) -> bool {
        const EPS: f64 = 1e-9;
        let fu = (x - self.origin[0]) * self.inv_cell - index_f64(i);
        let fv = (y - self.origin[1]) * self.inv_cell - index_f64(j);
        // Plain comparisons: `RangeInclusive::contains` costs about 100 instructions a
        // vehicle-step more here (measured with callgrind); the same NaN-false result.
        #[allow(clippy::manual_range_contains)]
        let inside_cell = fu >= -EPS && fu <= 1.0 + EPS && fv >= -EPS && fv <= 1.0 + EPS;
        inside_cell
            && match half {
                Half::Lower => fu >= fv - EPS,
                Half::Upper => fv >= fu - EPS,
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tilted() -> Heightfield {
        // The plane z = 0.1 x - 0.2 y + 1 sampled on a 5 x 4 grid.
        Heightfield::from_fn(5, 4, 2.0, [-3.0, -1.0], |x, y| 0.1 * x - 0.2 * y + 1.0).unwrap()
    }

    #[test]
    fn a_sampled_plane_is_reproduced_exactly_including_its_normal() {
        let hf = tilted();
        let n_want = Vec3::new(-0.1, 0.2, 1.0).normalize_or_zero();
        for &(x, y) in &[
            (-3.0, -1.0),
            (0.3, 0.7),
            (1.0, 1.0),
            (4.99, 4.99),
            (-1.0, 3.0),
        ] {
            let s = hf.sample(x, y).unwrap();
            // Piecewise-linear interpolation of a plane is that plane (rounding only).
            assert!((s.height - (0.1 * x - 0.2 * y + 1.0)).abs() < 1e-12);
            assert!((s.normal - n_want).length() < 1e-12);
        }
    }

    #[test]
    fn height_is_continuous_across_cell_seams_and_diagonals() {
        let hf = Heightfield::from_fn(12, 12, 1.5, [0.0, 0.0], |x, y| {
            0.8 * crate::math::sin(0.9 * x) + 0.5 * crate::math::cos(1.3 * y) + 0.05 * x * y
        })
        .unwrap();
        let eps = 1e-7;
        // Steepest facet slope bounds how much the height may change over 2 eps.
        let max_slope = 4.0;
        for k in 0..200 {
            let t = 0.37 + 0.0711 * k as f64;
            let seam = 1.5 * (1 + k % 9) as f64;
            let pairs = [
                ((seam - eps, t), (seam + eps, t)), // vertical seam x = const
                ((t, seam - eps), (t, seam + eps)), // horizontal seam y = const
            ];
            for ((x0, y0), (x1, y1)) in pairs {
                let (a, b) = (hf.height_at(x0, y0).unwrap(), hf.height_at(x1, y1).unwrap());
                assert!(
                    (a - b).abs() <= max_slope * 2.0 * eps,
                    "step of {} at a seam",
                    a - b
                );
            }
            // Across the cell diagonal u = v.
            let (u, v) = (0.3 + 0.05 * (k % 13) as f64, 0.3 + 0.05 * (k % 13) as f64);
            let (x, y) = (1.5 * (2.0 + u), 1.5 * (3.0 + v));
            let (a, b) = (
                hf.height_at(x + eps, y - eps).unwrap(),
                hf.height_at(x - eps, y + eps).unwrap(),
            );
            assert!(
                (a - b).abs() <= max_slope * 4.0 * eps,
                "step of {} at a diagonal",
                a - b
            );
        }
    }

    #[test]
    fn a_cast_through_a_grid_vertex_or_edge_is_never_missed() {
        let hf = Heightfield::from_fn(6, 6, 1.0, [0.0, 0.0], |x, y| 0.2 * x - 0.1 * y).unwrap();
        for &(x, y) in &[
            (2.0, 3.0),
            (2.0, 3.5),
            (2.5, 3.0),
            (2.5, 2.5),
            (5.0, 5.0),
            (0.0, 0.0),
        ] {
            let (t, _) = hf
                .raycast(Vec3::new(x, y, 5.0), -Vec3::Z, 10.0)
                .expect("hit");
            assert!((5.0 - t - (0.2 * x - 0.1 * y)).abs() < 1e-12);
        }
    }

    #[test]
    fn outside_the_grid_there_is_no_ground() {
        let hf = tilted();
        assert!(hf.height_at(-3.1, 0.0).is_none());
        assert!(hf.height_at(0.0, 5.1).is_none());
    }

    #[test]
    fn a_vertical_cast_lands_on_the_sampled_height() {
        let hf = Heightfield::from_fn(9, 9, 1.0, [0.0, 0.0], |x, y| {
            0.3 * crate::math::sin(x) * crate::math::cos(0.7 * y)
        })
        .unwrap();
        for k in 0..50 {
            let x = 0.13 + 0.157 * k as f64;
            let y = 7.9 - 0.149 * k as f64;
            let (t, _) = hf
                .raycast(Vec3::new(x, y, 2.0), -Vec3::Z, 5.0)
                .expect("ray must hit");
            // Exact ray-triangle intersection: only rounding separates the two.
            assert!((2.0 - t - hf.height_at(x, y).unwrap()).abs() < 1e-12);
        }
    }

    #[test]
    fn an_oblique_cast_hits_the_same_point_a_plane_cast_would() {
        let hf = tilted();
        let dir = Vec3::new(0.3, -0.2, -1.0).normalize_or_zero();
        let origin = Vec3::new(0.5, 0.5, 3.0);
        let (t, n) = hf.raycast(origin, dir, 10.0).unwrap();
        let plane = crate::terrain::Plane::from_point_normal(
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(-0.1, 0.2, 1.0),
        );
        let t_plane = plane.raycast(origin, dir, 10.0).unwrap();
        assert!((t - t_plane).abs() < 1e-12);
        assert!((n - plane.normal).length() < 1e-12);
    }

    #[test]
    fn a_grid_whose_sample_count_overflows_is_too_large_not_a_panic_or_a_wrap() {
        let big = usize::MAX / 2 + 1;
        let too_large = Err(HeightfieldError::TooLarge { nx: big, ny: 4 });
        // `big * 4` wraps to 0 in release: an empty sample list used to pass for it.
        assert_eq!(
            Heightfield::new(big, 4, 1.0, [0.0; 2], Vec::new()),
            too_large
        );
        assert_eq!(
            Heightfield::new(big, 4, 1.0, [0.0; 2], vec![0.0; 8]),
            too_large
        );
        assert_eq!(
            Heightfield::from_fn(big, 4, 1.0, [0.0; 2], |_, _| 0.0),
            too_large
        );
        // `nx * ny` fits in a usize, but not its samples' bytes.
        let half = 1usize << (usize::BITS / 2 - 1);
        assert_eq!(
            Heightfield::from_fn(half, half, 1.0, [0.0; 2], |_, _| 0.0),
            Err(HeightfieldError::TooLarge { nx: half, ny: half })
        );
        assert!(HeightfieldError::TooLarge { nx: big, ny: 4 }
            .to_string()
            .contains("more than memory can address"));
    }

    #[test]
    fn a_cell_size_whose_reciprocal_overflows_is_a_bad_grid() {
        for c in [
            1e-310,
            f64::MIN_POSITIVE / 2.0,
            0.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert_eq!(
                Heightfield::new(2, 2, c, [0.0; 2], vec![0.0; 4]),
                Err(HeightfieldError::BadGrid),
                "cell size {c}"
            );
        }
        let hf = Heightfield::new(2, 2, f64::MIN_POSITIVE, [0.0; 2], vec![0.0; 4]).unwrap();
        assert!(hf.inv_cell.is_finite());
    }
}
