//! Surfaces and the friction map: which ground friction constant Kf (MODEL.md, eq. (5),
//! (7)) applies where.

/// A ground surface with its friction constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Short lowercase name, used by scenario files and the viewer ("asphalt", "ice").
    pub name: &'static str,
    /// Kf: the tyre-road friction coefficient of this surface, dimensionless, in [0, 1]
    /// by the paper's definition (the model multiplies it by the vehicle's `tyre_grip`).
    pub friction: f64,
}

impl Surface {
    /// Dry asphalt, Kf = 0.9. Peak tyre-road coefficients of dry asphalt are tabulated at
    /// 0.8-0.9 (J. Y. Wong, *Theory of Ground Vehicles*, 3rd ed., 2001, Table 1.3).
    pub const ASPHALT: Surface = Surface {
        name: "asphalt",
        friction: 0.9,
    };
    /// Wet asphalt, Kf = 0.6 (Wong, Table 1.3: 0.5-0.7).
    pub const WET_ASPHALT: Surface = Surface {
        name: "wet_asphalt",
        friction: 0.6,
    };
    /// Loose gravel, Kf = 0.6 (Wong, Table 1.3: gravel 0.6).
    pub const GRAVEL: Surface = Surface {
        name: "gravel",
        friction: 0.6,
    };
    /// Dry grass, Kf = 0.45. No value in Wong's table; chosen between gravel and snow
    /// and documented as a project choice in docs/tuning.md.
    pub const GRASS: Surface = Surface {
        name: "grass",
        friction: 0.45,
    };
    /// Hard-packed snow, Kf = 0.2 (Wong, Table 1.3: snow, hard-packed 0.2).
    pub const SNOW: Surface = Surface {
        name: "snow",
        friction: 0.2,
    };
    /// Ice, Kf = 0.1 (Wong, Table 1.3: ice 0.1).
    pub const ICE: Surface = Surface {
        name: "ice",
        friction: 0.1,
    };

    /// The built-in surfaces, in the order of their palette index in
    /// [`FrictionMap::standard`] (asphalt = 0).
    pub const STANDARD: [Surface; 6] = [
        Surface::ASPHALT,
        Surface::WET_ASPHALT,
        Surface::GRAVEL,
        Surface::GRASS,
        Surface::SNOW,
        Surface::ICE,
    ];

    /// A built-in surface by name.
    pub fn by_name(name: &str) -> Option<Surface> {
        Surface::STANDARD.iter().copied().find(|s| s.name == name)
    }

    /// Whether Kf is a number in [0, 1], the range every constructor that takes a
    /// surface accepts (NaN and infinities fail).
    #[inline]
    pub fn has_valid_friction(&self) -> bool {
        self.friction >= 0.0 && self.friction <= 1.0
    }
}

/// Errors building a friction map.
#[derive(Clone, Debug, PartialEq)]
pub enum FrictionMapError {
    /// `cells.len()` is not `nx * ny`.
    WrongCellCount {
        /// nx * ny.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A cell names a palette entry that does not exist.
    BadSurfaceIndex {
        /// Index of the cell (row-major, x fastest).
        cell: usize,
        /// The palette index it holds.
        index: u8,
    },
    /// The `outside` index names a palette entry that does not exist.
    BadOutsideIndex {
        /// The palette index `outside` holds.
        index: u8,
        /// How many surfaces the palette has.
        palette_len: usize,
    },
    /// The palette is empty or holds more than 256 surfaces.
    BadPalette,
    /// A palette surface has a friction outside [0, 1] or not finite.
    BadFriction {
        /// Palette index.
        index: usize,
    },
    /// Cell size not finite and positive, or origin not finite.
    BadGrid,
    /// `nx * ny` cells do not fit in memory's address range (`nx * ny` overflows
    /// `usize` or passes `isize::MAX`).
    TooLarge {
        /// Cells along x.
        nx: usize,
        /// Cells along y.
        ny: usize,
    },
}

impl core::fmt::Display for FrictionMapError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FrictionMapError::WrongCellCount { expected, got } => {
                write!(
                    f,
                    "friction map: expected {expected} cells (nx*ny), got {got}"
                )
            }
            FrictionMapError::BadSurfaceIndex { cell, index } => {
                write!(
                    f,
                    "friction map: cell {cell} names surface {index}, which is not in the palette"
                )
            }
            FrictionMapError::BadOutsideIndex { index, palette_len } => {
                write!(
                    f,
                    "friction map: `outside` names surface {index}, which is not in the palette (indices 0 to {})",
                    palette_len.saturating_sub(1)
                )
            }
            FrictionMapError::BadPalette => {
                write!(f, "friction map: palette must hold 1 to 256 surfaces")
            }
            FrictionMapError::BadFriction { index } => {
                write!(
                    f,
                    "friction map: surface {index} has a friction outside [0, 1]"
                )
            }
            FrictionMapError::BadGrid => {
                write!(
                    f,
                    "friction map: cell size must be finite and > 0, origin finite"
                )
            }
            FrictionMapError::TooLarge { nx, ny } => {
                write!(
                    f,
                    "friction map: {nx} x {ny} cells are more than memory can address"
                )
            }
        }
    }
}

impl std::error::Error for FrictionMapError {}

/// Which surface lies where: a regular grid of palette indices over the world XY plane.
/// Points outside the grid get the `outside` surface (palette index).
///
/// The map is independent of the ground's shape, so a plane or a heightfield can carry
/// patches of ice or gravel; a heightfield usually shares its grid (one entry per cell).
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionMap {
    /// World x, y of the corner of cell (0, 0) (m).
    pub origin: [f64; 2],
    /// Edge length of a square cell (m), > 0.
    pub cell_size: f64,
    /// Number of cells along world x.
    pub nx: usize,
    /// Number of cells along world y.
    pub ny: usize,
    /// Palette index per cell, row-major with x fastest: `cells[j * nx + i]`.
    pub cells: Vec<u8>,
    /// The surfaces that cell indices refer to.
    pub palette: Vec<Surface>,
    /// Palette index used outside the grid (and everywhere when the grid is empty).
    pub outside: u8,
}

impl FrictionMap {
    /// One surface everywhere.
    pub fn uniform(surface: Surface) -> FrictionMap {
        FrictionMap {
            origin: [0.0, 0.0],
            cell_size: 1.0,
            nx: 0,
            ny: 0,
            cells: Vec::new(),
            palette: vec![surface],
            outside: 0,
        }
    }

    /// A grid over the standard palette ([`Surface::STANDARD`]), every cell asphalt;
    /// paint patches with [`FrictionMap::paint_rect`]. Refused as
    /// [`FrictionMap::validate`] refuses: a cell size that is not finite and > 0 or an
    /// origin that is not finite ([`FrictionMapError::BadGrid`]), and `nx * ny`
    /// overflowing `usize` or passing `isize::MAX` ([`FrictionMapError::TooLarge`]).
    pub fn standard(
        origin: [f64; 2],
        cell_size: f64,
        nx: usize,
        ny: usize,
    ) -> Result<FrictionMap, FrictionMapError> {
        let n = cell_count(nx, ny)?;
        let mut map = FrictionMap {
            origin,
            cell_size,
            nx,
            ny,
            cells: Vec::new(),
            palette: Surface::STANDARD.to_vec(),
            outside: 0,
        };
        if !(cell_size > 0.0 && cell_size.is_finite())
            || !origin[0].is_finite()
            || !origin[1].is_finite()
        {
            return Err(FrictionMapError::BadGrid);
        }
        map.cells = vec![0; n];
        map.validate()?;
        Ok(map)
    }

    /// Checks sizes, indices and friction values.
    pub fn validate(&self) -> Result<(), FrictionMapError> {
        if self.palette.is_empty() || self.palette.len() > 256 {
            return Err(FrictionMapError::BadPalette);
        }
        for (index, s) in self.palette.iter().enumerate() {
            if !(s.friction >= 0.0 && s.friction <= 1.0) {
                return Err(FrictionMapError::BadFriction { index });
            }
        }
        if !(self.cell_size > 0.0 && self.cell_size.is_finite())
            || !self.origin[0].is_finite()
            || !self.origin[1].is_finite()
        {
            return Err(FrictionMapError::BadGrid);
        }
        let expected = cell_count(self.nx, self.ny)?;
        if self.cells.len() != expected {
            return Err(FrictionMapError::WrongCellCount {
                expected,
                got: self.cells.len(),
            });
        }
        if self.outside as usize >= self.palette.len() {
            return Err(FrictionMapError::BadOutsideIndex {
                index: self.outside,
                palette_len: self.palette.len(),
            });
        }
        if let Some((cell, &index)) = self
            .cells
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= self.palette.len())
        {
            return Err(FrictionMapError::BadSurfaceIndex { cell, index });
        }
        Ok(())
    }

    /// Sets every cell whose centre lies in the world rectangle [x0, x1] x [y0, y1] to
    /// palette index `index`.
    pub fn paint_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, index: u8) {
        for j in 0..self.ny {
            let yc = self.origin[1] + (j as f64 + 0.5) * self.cell_size;
            if yc < y0 || yc > y1 {
                continue;
            }
            for i in 0..self.nx {
                let xc = self.origin[0] + (i as f64 + 0.5) * self.cell_size;
                if xc >= x0 && xc <= x1 {
                    self.cells[j * self.nx + i] = index;
                }
            }
        }
    }

    /// Palette index of the surface under world point (x, y).
    #[inline]
    pub fn surface_index_at(&self, x: f64, y: f64) -> u8 {
        // A uniform map (no cells) is `outside` everywhere; skip the divisions.
        if self.cells.is_empty() {
            return self.outside;
        }
        let u = (x - self.origin[0]) / self.cell_size;
        let v = (y - self.origin[1]) / self.cell_size;
        if u >= 0.0 && v >= 0.0 && u < self.nx as f64 && v < self.ny as f64 {
            self.cells[v as usize * self.nx + u as usize]
        } else {
            self.outside
        }
    }

    /// The surface under world point (x, y).
    #[inline]
    pub fn surface_at(&self, x: f64, y: f64) -> Surface {
        self.palette[self.surface_index_at(x, y) as usize]
    }
}

/// `nx * ny`, or [`FrictionMapError::TooLarge`] when it overflows or passes
/// `isize::MAX` (the most bytes a `Vec` holds).
fn cell_count(nx: usize, ny: usize) -> Result<usize, FrictionMapError> {
    nx.checked_mul(ny)
        .filter(|&n| n <= isize::MAX as usize)
        .ok_or(FrictionMapError::TooLarge { nx, ny })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_friction_outside_zero_to_one_is_refused_naming_its_palette_entry_and_the_ends_are_kept() {
        let surface = |friction| Surface {
            name: "test",
            friction,
        };
        for kf in [0.0, 1.0, 0.5] {
            assert_eq!(
                FrictionMap::uniform(surface(kf)).validate(),
                Ok(()),
                "Kf {kf}"
            );
        }
        for kf in [1.0 + 1e-12, -1e-12, 1.5, f64::NAN, f64::INFINITY] {
            assert_eq!(
                FrictionMap::uniform(surface(kf)).validate(),
                Err(FrictionMapError::BadFriction { index: 0 }),
                "Kf {kf}"
            );
            assert!(crate::Terrain::flat().with_surface(surface(kf)).is_err());
        }
        // The entry named is the bad one, not the first.
        let mut map = FrictionMap::standard([0.0, 0.0], 1.0, 2, 2).unwrap();
        map.palette[3].friction = 1.2;
        assert_eq!(
            map.validate(),
            Err(FrictionMapError::BadFriction { index: 3 })
        );
    }

    #[test]
    fn an_outside_index_past_the_palette_is_named_as_outside_not_as_a_cell() {
        let mut map = FrictionMap::standard([0.0, 0.0], 1.0, 2, 2).unwrap();
        map.outside = 6;
        let e = map.validate().unwrap_err();
        assert_eq!(
            e,
            FrictionMapError::BadOutsideIndex {
                index: 6,
                palette_len: 6
            }
        );
        let text = e.to_string();
        assert!(text.contains("`outside` names surface 6"), "{text}");
        assert!(!text.contains("cell"), "{text}");
        // A bad cell is still named by its index.
        map.outside = 0;
        map.cells[3] = 9;
        let text = map.validate().unwrap_err().to_string();
        assert!(text.contains("cell 3 names surface 9"), "{text}");
    }
}
