//! A grid over x and y of a triangle mesh's triangles: each cell lists every triangle
//! whose prism (the triangle swept by the mesh's thickness along its normal both ways)
//! overlaps the cell's footprint, at any height. A wheel's cast or a chassis point then
//! reads one to four cells, as on a heightfield, instead of walking the hierarchy; the
//! hierarchy stays for queries that span many cells.

use crate::math::{sqrt, Vec3};

/// The most cells along an axis.
const MAX_CELLS_PER_AXIS: usize = 2048;

/// Triangle references per triangle at most (on average): past it the cells double in
/// size, so a mesh of a few huge triangles among many small ones stays bounded.
const MAX_REFS_PER_TRIANGLE: u64 = 16;

/// The grid: cells of side `1 / inv_cell` from `origin`, row-major with x fastest.
#[derive(Clone, Debug)]
pub(super) struct Grid {
    /// World (x, y) of the corner of cell (0, 0) (m).
    origin: [f64; 2],
    /// 1 / cell side (1/m).
    inv_cell: f64,
    /// Cells along x and y.
    n: [usize; 2],
    /// Cell `k` lists `refs[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    /// Triangle indices, ascending within each cell.
    refs: Vec<u32>,
    /// Per cell: the highest solid top of the triangles it lists (m, world z; `-inf`
    /// for an empty cell), so a bound over a rectangle reads one number per cell.
    tops: Vec<f64>,
    /// Per cell: whether any triangle it lists is a wall (given as such to
    /// [`Grid::build`]), which chassis points are swept against.
    walls: Vec<bool>,
    /// Whether any cell lists a wall.
    any_wall: bool,
}

impl Grid {
    /// The grid over triangles with the given prism bounds (world `lo`, `hi`), solid
    /// tops (m, world z) and whether each is a wall.
    pub(super) fn build(bounds: &[(Vec3, Vec3)], solid_tops: &[f64], walls: &[bool]) -> Grid {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (l, h) in bounds {
            lo = [lo[0].min(l.x), lo[1].min(l.y)];
            hi = [hi[0].max(h.x), hi[1].max(h.y)];
        }
        let extent = [(hi[0] - lo[0]).max(1e-3), (hi[1] - lo[1]).max(1e-3)];
        // About one triangle's footprint per cell, within the axis limit.
        let mut cell = sqrt(extent[0] * extent[1] / bounds.len() as f64)
            .max(extent[0] / MAX_CELLS_PER_AXIS as f64)
            .max(extent[1] / MAX_CELLS_PER_AXIS as f64);
        loop {
            let grid = Grid::empty(lo, extent, cell);
            let refs: u64 = bounds
                .iter()
                .map(|(l, h)| {
                    let [i0, i1, j0, j1] = grid.span(l.x, l.y, h.x, h.y);
                    ((i1 - i0 + 1) * (j1 - j0 + 1)) as u64
                })
                .sum();
            if refs <= MAX_REFS_PER_TRIANGLE * bounds.len() as u64 + (grid.n[0] * grid.n[1]) as u64
            {
                return grid.filled(bounds, solid_tops, walls);
            }
            cell *= 2.0;
        }
    }

    fn empty(lo: [f64; 2], extent: [f64; 2], cell: f64) -> Grid {
        let n = |e: f64| ((e / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_AXIS);
        Grid {
            origin: lo,
            inv_cell: 1.0 / cell,
            n: [n(extent[0]), n(extent[1])],
            start: Vec::new(),
            refs: Vec::new(),
            tops: Vec::new(),
            walls: Vec::new(),
            any_wall: false,
        }
    }

    /// Lists every triangle in the cells its bounds overlap (counting, then filling, so
    /// each cell's list is ascending).
    fn filled(mut self, bounds: &[(Vec3, Vec3)], solid_tops: &[f64], walls: &[bool]) -> Grid {
        let cells = self.n[0] * self.n[1];
        let mut count = vec![0u32; cells + 1];
        let spans: Vec<[usize; 4]> = bounds
            .iter()
            .map(|(l, h)| self.span(l.x, l.y, h.x, h.y))
            .collect();
        for &[i0, i1, j0, j1] in &spans {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    count[j * self.n[0] + i + 1] += 1;
                }
            }
        }
        for k in 0..cells {
            count[k + 1] += count[k];
        }
        let mut next = count.clone();
        self.refs = vec![0; count[cells] as usize];
        for (t, &[i0, i1, j0, j1]) in spans.iter().enumerate() {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let k = j * self.n[0] + i;
                    self.refs[next[k] as usize] = t as u32;
                    next[k] += 1;
                }
            }
        }
        self.tops = (0..cells)
            .map(|k| {
                self.refs[count[k] as usize..count[k + 1] as usize]
                    .iter()
                    .fold(f64::NEG_INFINITY, |m, &t| m.max(solid_tops[t as usize]))
            })
            .collect();
        self.walls = (0..cells)
            .map(|k| {
                self.refs[count[k] as usize..count[k + 1] as usize]
                    .iter()
                    .any(|&t| walls[t as usize])
            })
            .collect();
        self.any_wall = self.walls.iter().any(|&w| w);
        self.start = count;
        self
    }

    /// The cell index along one axis of coordinate `x`, clamped to the grid (monotonic
    /// in `x`, so a point inside a triangle's bounds falls in one of its cells).
    #[inline]
    fn index(&self, x: f64, axis: usize) -> usize {
        let u = (x - self.origin[axis]) * self.inv_cell;
        if u >= 0.0 {
            (u as usize).min(self.n[axis] - 1)
        } else {
            0
        }
    }

    /// The cells `[i0, i1] x [j0, j1]` that the rectangle overlaps, clamped to the grid.
    #[inline]
    fn span(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> [usize; 4] {
        [
            self.index(xmin, 0),
            self.index(xmax, 0),
            self.index(ymin, 1),
            self.index(ymax, 1),
        ]
    }

    /// The cells the rectangle overlaps (clamped to the grid), or `None` when that is
    /// more than `most` cells (the caller walks the hierarchy instead). Ask
    /// [`Grid::misses`] first: a rectangle off the grid clamps to its edge cells.
    #[inline]
    pub(super) fn cells(
        &self,
        xmin: f64,
        ymin: f64,
        xmax: f64,
        ymax: f64,
        most: usize,
    ) -> Option<[usize; 4]> {
        let s = self.span(xmin, ymin, xmax, ymax);
        ((s[1] - s[0] + 1) * (s[3] - s[2] + 1) <= most).then_some(s)
    }

    /// Whether the rectangle lies entirely off the grid (so no triangle is near it).
    #[inline]
    pub(super) fn misses(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> bool {
        let far = [
            self.origin[0] + self.n[0] as f64 / self.inv_cell,
            self.origin[1] + self.n[1] as f64 / self.inv_cell,
        ];
        xmax < self.origin[0] || ymax < self.origin[1] || xmin > far[0] || ymin > far[1]
    }

    /// The triangles listed in cell (i, j).
    #[inline]
    pub(super) fn refs(&self, i: usize, j: usize) -> &[u32] {
        let k = j * self.n[0] + i;
        &self.refs[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// The highest solid top of the triangles cell (i, j) lists (m, world z).
    #[inline]
    pub(super) fn top(&self, i: usize, j: usize) -> f64 {
        self.tops[j * self.n[0] + i]
    }

    /// Whether any cell the rectangle overlaps lists a wall (true also when it spans
    /// more than 16 cells, without looking; false when it lies off the grid).
    #[inline]
    pub(super) fn wall_near(&self, xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> bool {
        if !self.any_wall || self.misses(xmin, ymin, xmax, ymax) {
            return false;
        }
        let Some([i0, i1, j0, j1]) = self.cells(xmin, ymin, xmax, ymax, 16) else {
            return true;
        };
        (j0..=j1).any(|j| (i0..=i1).any(|i| self.walls[j * self.n[0] + i]))
    }

    /// Whether any cell lists a wall.
    #[inline]
    pub(super) fn any_wall(&self) -> bool {
        self.any_wall
    }

    /// Cells in the grid.
    pub(super) fn cell_count(&self) -> usize {
        self.tops.len()
    }

    /// References stored (for the memory a mesh takes).
    pub(super) fn ref_count(&self) -> usize {
        self.refs.len()
    }
}
