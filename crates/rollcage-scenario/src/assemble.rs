//! From parsed scenario types to a terrain and ready vehicles, with every value checked.

use std::path::Path;

use rollcage::{
    DriveLayout, FrictionMap, GroundPlaneReading, Heightfield, ModelReadings, Plane, Primitive,
    Quat, SpringMode, Surface, Terrain, TriangleMesh, Vec3, VehicleParams, VehicleSpec,
};

use crate::heightmap::{self, Raster};
use crate::spec::*;
use crate::ScenarioError;

/// A scenario built and checked, ready to run.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The parsed file.
    pub scenario: Scenario,
    /// Its terrain.
    pub terrain: Terrain,
    /// Its vehicles, in file order.
    pub vehicles: Vec<PreparedVehicle>,
    /// Steps to take: `round(duration / dt)`.
    pub steps: u64,
    /// A telemetry row every this many steps (>= 1).
    pub record_every: u64,
    /// World (x_min, y_min, x_max, y_max) of the terrain's finite part (heightfield
    /// extent, or a box around primitives and patches for planes), for plots.
    pub extent: Option<[f64; 4]>,
}

/// One vehicle, ready to run.
#[derive(Clone, Debug)]
pub struct PreparedVehicle {
    /// Label.
    pub name: String,
    /// Validated parameters.
    pub params: VehicleParams,
    /// Start (x, y) (m, world), heading (rad), lift (m).
    pub start: [f64; 4],
    /// Initial forward speed (m/s).
    pub speed: f64,
    /// Who drives.
    pub driver: DriverSpec,
}

/// A semantic error before it is located in the text.
pub(crate) struct Invalid {
    /// Dotted path of the field.
    path: String,
    /// Which `[[vehicles]]` entry it is in, to start the text search there.
    vehicle: Option<usize>,
    message: String,
}

impl Invalid {
    pub(crate) fn into_scenario_error(self, text: &str, file: &str) -> ScenarioError {
        let key = self
            .path
            .rsplit('.')
            .next()
            .unwrap_or("")
            .split('[')
            .next()
            .unwrap_or("")
            .to_string();
        ScenarioError {
            file: file.to_string(),
            location: locate(text, self.vehicle, &key),
            field: Some(self.path),
            message: self.message,
        }
    }
}

/// Finds where `key = ...` (or a `[... .key]` header) is written, after the start of
/// the `vehicle`-th `[[vehicles]]` entry when given. A best-effort search.
fn locate(text: &str, vehicle: Option<usize>, key: &str) -> Option<(usize, usize)> {
    if key.is_empty() {
        return None;
    }
    let mut offset = 0;
    let mut start_line = 0;
    if let Some(i) = vehicle {
        let mut seen = 0;
        let mut found = false;
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("[[vehicles]]") {
                if seen == i {
                    start_line = n;
                    found = true;
                    break;
                }
                seen += 1;
            }
        }
        if !found {
            start_line = 0;
        }
    }
    for (n, line) in text.lines().enumerate() {
        let len = line.len() + 1;
        if n >= start_line {
            let bytes = line.as_bytes();
            let mut from = 0;
            while let Some(p) = line[from..].find(key) {
                let at = from + p;
                let before_ok = at == 0 || !is_key_char(bytes[at - 1]);
                let rest = line[at + key.len()..].trim_start();
                let after_ok = rest.starts_with('=') || rest.starts_with(']');
                if before_ok && after_ok {
                    return Some(crate::line_col(text, offset + at));
                }
                from = at + key.len();
            }
        }
        offset += len;
    }
    None
}

fn is_key_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b == b'-'
}

fn bad(path: impl Into<String>, message: impl Into<String>) -> Invalid {
    Invalid {
        path: path.into(),
        vehicle: None,
        message: message.into(),
    }
}

fn finite_in(path: &str, v: f64, lo: f64, hi: f64) -> Result<f64, Invalid> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(bad(path, format!("{v} is outside [{lo}, {hi}]")))
    }
}

fn positive(path: &str, v: f64, hi: f64) -> Result<f64, Invalid> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(v)
    } else {
        Err(bad(path, format!("{v} must be > 0 and <= {hi}")))
    }
}

fn finite_vec(path: &str, v: &[f64]) -> Result<(), Invalid> {
    if v.iter().all(|x| x.is_finite() && x.abs() <= 1e7) {
        Ok(())
    } else {
        Err(bad(
            path,
            "every entry must be a finite number of at most 1e7",
        ))
    }
}

fn surface(path: &str, name: Option<&str>, friction: Option<f64>) -> Result<Surface, Invalid> {
    let name = name.unwrap_or("asphalt");
    let mut s = Surface::by_name(name).ok_or_else(|| {
        let names: Vec<&str> = Surface::STANDARD.iter().map(|s| s.name).collect();
        bad(
            path,
            format!(
                "unknown surface {name:?}; expected one of {}",
                names.join(", ")
            ),
        )
    })?;
    if let Some(f) = friction {
        s.friction = finite_in(&path.replace("surface", "friction"), f, 0.0, 1.0)?;
    }
    Ok(s)
}

/// A seeded hash of a lattice point to [-1, 1] (splitmix64).
fn lattice(seed: u64, i: i64, j: i64) -> f64 {
    let mut z = seed
        ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Value noise in [-1, 1] with smooth (cubic Hermite) interpolation.
fn value_noise(seed: u64, x: f64, y: f64) -> f64 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let (i, j) = (xi as i64, yi as i64);
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(fx), s(fy));
    let a = lattice(seed, i, j);
    let b = lattice(seed, i + 1, j);
    let c = lattice(seed, i, j + 1);
    let d = lattice(seed, i + 1, j + 1);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

fn procedural(p: &ProceduralSpec) -> Result<Heightfield, Invalid> {
    let base = "terrain.ground.procedural";
    let [nx, ny] = p.samples;
    if !(2..=4096).contains(&nx) || !(2..=4096).contains(&ny) {
        return Err(bad(
            format!("{base}.samples"),
            format!("[{nx}, {ny}]: each must be in [2, 4096]"),
        ));
    }
    let cell = positive(&format!("{base}.cell_size"), p.cell_size, 1000.0)?;
    let amp = finite_in(&format!("{base}.amplitude"), p.amplitude, 0.0, 1000.0)?;
    let wl = positive(&format!("{base}.wavelength"), p.wavelength, 1e6)?;
    if !(1..=8).contains(&p.octaves) {
        return Err(bad(format!("{base}.octaves"), "must be in [1, 8]"));
    }
    let origin = match p.origin {
        Some(o) => {
            finite_vec(&format!("{base}.origin"), &o)?;
            o
        }
        None => [-0.5 * (nx - 1) as f64 * cell, -0.5 * (ny - 1) as f64 * cell],
    };
    // Normalise so the octave sum stays within +-amplitude.
    let norm: f64 = (0..p.octaves).map(|o| 0.5f64.powi(o as i32)).sum();
    let seed = p.seed;
    let octaves = p.octaves;
    Heightfield::from_fn(nx, ny, cell, origin, |x, y| {
        let mut h = 0.0;
        for o in 0..octaves {
            let f = (1u64 << o) as f64 / wl;
            h += 0.5f64.powi(o as i32) * value_noise(seed.wrapping_add(o as u64), x * f, y * f);
        }
        amp * h / norm
    })
    .map_err(|e| bad(base, e.to_string()))
}

/// The terrain of an OBJ file read as `[terrain.ground.mesh]` reads it (the file's path
/// relative to `base_dir`), without a scenario file around it: faces whose material
/// names no surface, and the whole mesh when none does, are on `surface`. For the
/// faces that load meshes themselves (Python's `Terrain.from_obj`). The error names the
/// field as `MeshSpec` calls it (`scale`, `materials.RoadIce`, `file`) and what is wrong.
pub fn terrain_from_obj(
    m: &MeshSpec,
    base_dir: &Path,
    surface: Surface,
) -> Result<Terrain, String> {
    let mesh = obj_mesh(m, base_dir, surface).map_err(|e| {
        let field = e
            .path
            .strip_prefix("terrain.ground.mesh.")
            .unwrap_or(&e.path);
        format!("{field}: {}", e.message)
    })?;
    let own_surfaces = mesh.surfaces().is_some();
    let terrain = Terrain::mesh(mesh);
    if own_surfaces {
        Ok(terrain)
    } else {
        terrain
            .with_surface(surface)
            .map_err(|e| format!("surface: {e}"))
    }
}

/// The triangle mesh of `[terrain.ground.mesh]`: the OBJ file's vertices turned to
/// z up, scaled and offset, and its materials' surfaces (palette: `base`, then the
/// standard surfaces) where any face's material names one.
fn obj_mesh(m: &MeshSpec, base_dir: &Path, surface_base: Surface) -> Result<TriangleMesh, Invalid> {
    let base = "terrain.ground.mesh";
    let path = base_dir.join(&m.file);
    let scale = positive(&format!("{base}.scale"), m.scale, 1e6)?;
    finite_vec(&format!("{base}.offset"), &m.offset)?;
    let thickness = positive(&format!("{base}.thickness"), m.thickness, 1e3)?;
    let obj = crate::obj::read_obj(&path)
        .map_err(|e| bad(format!("{base}.file"), format!("{}: {e}", path.display())))?;
    let [ox, oy, oz] = m.offset;
    let vertices = obj
        .vertices
        .iter()
        .map(|v| {
            let w = match m.up {
                UpAxis::Z => *v,
                UpAxis::Y => Vec3::new(v.x, -v.z, v.y),
            };
            Vec3::new(w.x * scale + ox, w.y * scale + oy, w.z * scale + oz)
        })
        .collect();
    for key in m.materials.keys() {
        if !obj.materials.contains(key) {
            return Err(bad(
                format!("{base}.materials.{key}"),
                format!(
                    "{:?} is not a material of {} (it has: {})",
                    key,
                    m.file,
                    obj.materials.join(", ")
                ),
            ));
        }
    }
    // Palette index per file material: 0 (the base) or 1 + a standard surface's index.
    let mut index_of = Vec::with_capacity(obj.materials.len());
    for name in &obj.materials {
        let surface_name = m.materials.get(name).unwrap_or(name);
        let k = Surface::STANDARD
            .iter()
            .position(|s| s.name == surface_name);
        if k.is_none() && m.materials.contains_key(name) {
            return Err(bad(
                format!("{base}.materials.{name}"),
                format!(
                    "unknown surface {surface_name:?}; surfaces: {}",
                    Surface::STANDARD.map(|s| s.name).join(", ")
                ),
            ));
        }
        index_of.push(k.map_or(0u8, |k| k as u8 + 1));
    }
    let of: Vec<u8> = obj
        .triangle_materials
        .iter()
        .map(|t| t.map_or(0, |k| index_of[k as usize]))
        .collect();
    let mesh = TriangleMesh::with_thickness(vertices, obj.triangles, thickness)
        .map_err(|e| bad(format!("{base}.file"), format!("{}: {e}", path.display())))?;
    if of.iter().all(|&k| k == 0) {
        return Ok(mesh);
    }
    let mut palette = vec![surface_base];
    palette.extend(Surface::STANDARD);
    mesh.with_surfaces(palette, of)
        .map_err(|e| bad(format!("{base}.materials"), e.to_string()))
}

fn raster_heightfield(h: &HeightfieldSpec, base_dir: &Path) -> Result<Heightfield, Invalid> {
    let base = "terrain.ground.heightfield";
    let path = base_dir.join(&h.file);
    let format = match h.format {
        Some(f) => f,
        None => {
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            match ext.as_str() {
                "png" => RasterFormat::Png,
                "npy" => RasterFormat::Npy,
                "tif" | "tiff" => RasterFormat::Tiff,
                _ => {
                    return Err(bad(
                        format!("{base}.format"),
                        format!(
                            "cannot tell the format of {:?} from its extension; set format = \"png\", \"npy\" or \"tiff\"",
                            h.file
                        ),
                    ))
                }
            }
        }
    };
    let read = match format {
        RasterFormat::Png => heightmap::read_png(&path),
        RasterFormat::Npy => heightmap::read_npy(&path),
        RasterFormat::Tiff => heightmap::read_tiff(&path),
    };
    let raster: Raster =
        read.map_err(|e| bad(format!("{base}.file"), format!("{}: {e}", path.display())))?;
    let scale = finite_in(&format!("{base}.height_scale"), h.height_scale, -1e4, 1e4)?;
    let offset = finite_in(&format!("{base}.height_offset"), h.height_offset, -1e5, 1e5)?;
    let cell = match (h.cell_size, raster.pixel_scale) {
        (Some(c), _) => positive(&format!("{base}.cell_size"), c, 1e4)?,
        (None, Some([sx, sy])) if sx > 0.0 && (sx - sy).abs() <= 1e-9 * sx && sx <= 1e4 => sx,
        (None, Some([sx, sy])) => {
            return Err(bad(
                format!("{base}.cell_size"),
                format!("the GeoTIFF's pixels are {sx} x {sy}, not square; give cell_size (m)"),
            ))
        }
        (None, None) => {
            return Err(bad(
                format!("{base}.cell_size"),
                "required for this file: the distance between samples (m), > 0",
            ))
        }
    };
    let (w, hgt) = (raster.width, raster.height);
    let origin = match (h.origin, raster.tiepoint) {
        (Some(o), _) => {
            finite_vec(&format!("{base}.origin"), &o)?;
            o
        }
        (None, Some(([i, j], [x, y]))) if h.first_row == FirstRow::North => [
            x + (0.5 - i) * cell,
            y - ((hgt - 1) as f64 - j + 0.5) * cell,
        ],
        _ => [-0.5 * (w - 1) as f64 * cell, -0.5 * (hgt - 1) as f64 * cell],
    };
    if !(origin[0].is_finite() && origin[1].is_finite()) {
        return Err(bad(format!("{base}.origin"), "not finite"));
    }
    let mut heights = Vec::with_capacity(w * hgt);
    for j in 0..hgt {
        let row = match h.first_row {
            FirstRow::North => hgt - 1 - j,
            FirstRow::South => j,
        };
        heights.extend(
            raster.values[row * w..(row + 1) * w]
                .iter()
                .map(|v| offset + scale * v),
        );
    }
    if let Some(k) = heights.iter().position(|v| !v.is_finite()) {
        return Err(bad(
            format!("{base}.file"),
            format!("sample {k} is not a finite number (no-data values are not supported)"),
        ));
    }
    if h.zero_floor {
        let lo = heights.iter().copied().fold(f64::INFINITY, f64::min) - offset;
        for v in &mut heights {
            *v -= lo;
        }
    }
    Heightfield::new(w, hgt, cell, origin, heights).map_err(|e| bad(base, e.to_string()))
}

fn build_terrain(t: &TerrainSpec, base_dir: &Path) -> Result<(Terrain, Option<[f64; 4]>), Invalid> {
    let is_scene = matches!(t.ground, GroundSpec::Scene { .. });
    if is_scene && (t.surface.is_some() || t.friction.is_some() || !t.patches.is_empty()) {
        return Err(bad(
            "terrain.surface",
            "a scene ground carries its own surfaces: remove surface, friction and patches",
        ));
    }
    let base = surface("terrain.surface", t.surface.as_deref(), t.friction)?;
    let mut extent: Option<[f64; 4]> = None;
    let grow = |e: &mut Option<[f64; 4]>, b: [f64; 4]| {
        *e = Some(match *e {
            None => b,
            Some(a) => [
                a[0].min(b[0]),
                a[1].min(b[1]),
                a[2].max(b[2]),
                a[3].max(b[3]),
            ],
        });
    };
    let mut terrain = match &t.ground {
        GroundSpec::Flat { height } => {
            let z = finite_in("terrain.ground.flat.height", *height, -1e5, 1e5)?;
            Terrain::plane(Plane::horizontal(z))
                .map_err(|e| bad("terrain.ground.flat", e.to_string()))?
        }
        GroundSpec::Plane {
            slope_deg,
            heading_deg,
            height,
        } => {
            let s = finite_in("terrain.ground.plane.slope_deg", *slope_deg, 0.0, 59.999)?;
            let hd = finite_in("terrain.ground.plane.heading_deg", *heading_deg, -1e4, 1e4)?;
            let z = finite_in("terrain.ground.plane.height", *height, -1e5, 1e5)?;
            let mut p = Plane::slope(s.to_radians(), hd.to_radians());
            p.offset = p.normal.z * z;
            Terrain::plane(p).map_err(|e| bad("terrain.ground.plane", e.to_string()))?
        }
        GroundSpec::Scene { name } => rollcage::scenes::by_name(name).ok_or_else(|| {
            bad(
                "terrain.ground.scene.name",
                format!(
                    "unknown scene {name:?}; expected one of {}",
                    rollcage::scenes::NAMES.join(", ")
                ),
            )
        })?,
        GroundSpec::Heightfield(h) => Terrain::heightfield(raster_heightfield(h, base_dir)?),
        GroundSpec::Procedural(p) => Terrain::heightfield(procedural(p)?),
        GroundSpec::Mesh(m) => Terrain::mesh(obj_mesh(m, base_dir, base)?),
    };
    if let rollcage::Ground::Mesh(m) = terrain.ground() {
        let (lo, hi) = m.vertices().iter().fold(
            ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
            |(lo, hi), v| {
                (
                    [lo[0].min(v.x), lo[1].min(v.y)],
                    [hi[0].max(v.x), hi[1].max(v.y)],
                )
            },
        );
        grow(&mut extent, [lo[0], lo[1], hi[0], hi[1]]);
    }
    if let rollcage::Ground::Heightfield(hf) = terrain.ground() {
        let o = hf.origin();
        let e = hf.extent();
        grow(&mut extent, [o[0], o[1], o[0] + e[0], o[1] + e[1]]);
    }
    // A mesh whose materials give surfaces carries its own palette (the base first).
    let own_surfaces =
        matches!(terrain.ground(), rollcage::Ground::Mesh(m) if m.surfaces().is_some());
    if !is_scene && !own_surfaces {
        terrain = terrain
            .with_surface(base)
            .map_err(|e| bad("terrain.friction", e.to_string()))?;
    }
    for (k, p) in t.primitives.iter().enumerate() {
        let path = format!("terrain.primitives[{k}]");
        let prim = match p {
            PrimitiveSpec::Ramp {
                start,
                heading_deg,
                length,
                width,
                height,
                surface: s,
            } => {
                finite_vec(&format!("{path}.ramp.start"), start)?;
                let hd = finite_in(&format!("{path}.ramp.heading_deg"), *heading_deg, -1e4, 1e4)?;
                let l = positive(&format!("{path}.ramp.length"), *length, 1e4)?;
                let w = positive(&format!("{path}.ramp.width"), *width, 1e4)?;
                let h = positive(&format!("{path}.ramp.height"), *height, 1e4)?;
                let srf = surface(&format!("{path}.ramp.surface"), s.as_deref(), None)?;
                let r = l.max(w);
                grow(
                    &mut extent,
                    [start[0] - r, start[1] - r, start[0] + r, start[1] + r],
                );
                Primitive::ramp(Vec3::from_array(*start), hd.to_radians(), l, w, h, srf)
            }
            PrimitiveSpec::Box {
                center,
                half_extents,
                yaw_deg,
                surface: s,
            } => {
                finite_vec(&format!("{path}.box.center"), center)?;
                for (i, v) in half_extents.iter().enumerate() {
                    positive(&format!("{path}.box.half_extents[{i}]"), *v, 1e4)?;
                }
                let yaw = finite_in(&format!("{path}.box.yaw_deg"), *yaw_deg, -1e4, 1e4)?;
                let srf = surface(&format!("{path}.box.surface"), s.as_deref(), None)?;
                let r = half_extents[0].hypot(half_extents[1]);
                grow(
                    &mut extent,
                    [center[0] - r, center[1] - r, center[0] + r, center[1] + r],
                );
                Primitive::cuboid(
                    Vec3::from_array(*center),
                    Vec3::from_array(*half_extents),
                    Quat::from_axis_angle(Vec3::Z, yaw.to_radians()),
                    srf,
                )
            }
        }
        .map_err(|e| bad(path.clone(), e.to_string()))?;
        terrain.add_primitive(prim);
    }
    if !t.patches.is_empty() {
        let cell = finite_in("terrain.friction_cell", t.friction_cell, 0.05, 100.0)?;
        let mut palette = vec![base];
        let mut rects = Vec::new();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for (k, p) in t.patches.iter().enumerate() {
            let path = format!("terrain.patches[{k}]");
            let s = surface(&format!("{path}.surface"), Some(&p.surface), p.friction)?;
            finite_vec(&format!("{path}.min"), &p.min)?;
            finite_vec(&format!("{path}.max"), &p.max)?;
            if !(p.max[0] > p.min[0] && p.max[1] > p.min[1]) {
                return Err(bad(
                    format!("{path}.max"),
                    "each coordinate must exceed min's",
                ));
            }
            if palette.len() >= 255 {
                return Err(bad(path, "at most 254 patches"));
            }
            palette.push(s);
            rects.push((p.min, p.max, (palette.len() - 1) as u8));
            x0 = x0.min(p.min[0]);
            y0 = y0.min(p.min[1]);
            x1 = x1.max(p.max[0]);
            y1 = y1.max(p.max[1]);
        }
        grow(&mut extent, [x0, y0, x1, y1]);
        let nx = ((x1 - x0) / cell).ceil() as usize + 1;
        let ny = ((y1 - y0) / cell).ceil() as usize + 1;
        if nx.saturating_mul(ny) > 16_000_000 {
            return Err(bad(
                "terrain.friction_cell",
                format!("the patches span {nx} x {ny} cells; use a larger friction_cell"),
            ));
        }
        let mut map = FrictionMap {
            origin: [x0, y0],
            cell_size: cell,
            nx,
            ny,
            cells: vec![0; nx * ny],
            palette,
            outside: 0,
        };
        for (a, b, i) in rects {
            map.paint_rect(a[0], a[1], b[0], b[1], i);
        }
        terrain = terrain
            .with_friction_map(map)
            .map_err(|e| bad("terrain.patches", e.to_string()))?;
    }
    Ok((terrain, extent))
}

fn params_for(v: &VehicleEntry, k: usize) -> Result<VehicleParams, Invalid> {
    let base = format!("vehicles[{k}]");
    let mut p = match (&v.preset, &v.spec) {
        (Some(_), Some(_)) => {
            return Err(bad(
                format!("{base}.spec"),
                "give either preset or spec, not both",
            ))
        }
        (Some(name), None) => VehicleParams::preset(name).ok_or_else(|| {
            bad(
                format!("{base}.preset"),
                format!(
                    "unknown preset {name:?}; expected one of {}",
                    VehicleParams::PRESETS.join(", ")
                ),
            )
        })?,
        (None, Some(s)) => {
            let d = VehicleSpec::default();
            let spec = VehicleSpec {
                mass: s.mass.unwrap_or(d.mass),
                wheelbase: s.wheelbase.unwrap_or(d.wheelbase),
                track: s.track.unwrap_or(d.track),
                com_height: s.com_height.unwrap_or(d.com_height),
                zero_to_100_kmh_s: s.zero_to_100_kmh_s.unwrap_or(d.zero_to_100_kmh_s),
                top_speed_kmh: s.top_speed_kmh.unwrap_or(d.top_speed_kmh),
                max_lateral_g: s.max_lateral_g.unwrap_or(d.max_lateral_g),
                front_weight_fraction: s.front_weight_fraction.unwrap_or(d.front_weight_fraction),
                drive: s.drive.map_or(d.drive, drive_layout),
            };
            VehicleParams::from_spec(&spec)
                .map_err(|e| bad(format!("{base}.{}", e.field), e.reason))?
        }
        (None, None) => VehicleParams::sedan(),
    };
    let o = &v.set;
    macro_rules! set {
        ($($f:ident),*) => { $( if let Some(x) = o.$f { p.$f = x; } )* };
    }
    set!(
        mass,
        wheel_radius,
        suspension_rest_length,
        suspension_travel,
        anti_roll_stiffness_front,
        anti_roll_stiffness_rear,
        max_steer_angle,
        cornering_constant,
        tyre_grip,
        drive_force,
        brake_force,
        brake_front_share,
        handbrake_force,
        drag_constant,
        rolling_resistance,
        chassis_contact_frequency_hz,
        chassis_contact_damping_ratio,
        chassis_friction
    );
    if o.suspension_frequency_hz.is_some() || o.suspension_damping_ratio.is_some() {
        if o.suspension_stiffness.is_some() || o.suspension_damping.is_some() {
            return Err(bad(
                format!("{base}.set.suspension_stiffness"),
                "give either frequency/damping ratio or stiffness/damping, not both",
            ));
        }
        p.spring_mode = SpringMode::FrequencyAndDamping;
        set!(suspension_frequency_hz, suspension_damping_ratio);
    }
    if o.suspension_stiffness.is_some() || o.suspension_damping.is_some() {
        p.spring_mode = SpringMode::StiffnessAndDamping;
        set!(suspension_stiffness, suspension_damping);
    }
    if let Some(d) = o.inertia_diagonal {
        p.inertia_b = rollcage::math::Mat3::diagonal(Vec3::from_array(d));
    }
    if let Some(m) = o.wheel_mounts_b {
        p.wheel_mounts_b = m.map(Vec3::from_array);
    }
    if let Some(c) = o.chassis_center_b {
        p.chassis.center_b = Vec3::from_array(c);
    }
    if let Some(e) = o.chassis_half_extents {
        p.chassis.half_extents = Vec3::from_array(e);
    }
    if let Some(g) = o.gravity_w {
        p.gravity_w = Vec3::from_array(g);
    }
    if let Some(d) = o.drive {
        p.drive = drive_layout(d);
    }
    if let Some(r) = o.readings {
        p.readings = match r {
            ReadingsSpec::Project => ModelReadings::default(),
            ReadingsSpec::Paper => ModelReadings::paper(),
            ReadingsSpec::WheelDisc => ModelReadings {
                ground_plane: GroundPlaneReading::WheelDisc,
                ..ModelReadings::default()
            },
        };
    }
    p.validate().map_err(|e| {
        let field = match e.field.as_str() {
            "inertia_b" => "inertia_diagonal".to_string(),
            f if f.starts_with("chassis.center_b") => "chassis_center_b".into(),
            f if f.starts_with("chassis.half_extents") => "chassis_half_extents".into(),
            f => f.to_string(),
        };
        bad(format!("{base}.set.{field}"), e.reason)
    })?;
    Ok(p)
}

fn drive_layout(d: DriveSpec) -> DriveLayout {
    match d {
        DriveSpec::Front => DriveLayout::Front,
        DriveSpec::Rear => DriveLayout::Rear,
        DriveSpec::All => DriveLayout::All,
    }
}

fn check_driver(d: &DriverSpec, base: &str) -> Result<(), Invalid> {
    let speed =
        |name: &str, v: f64| finite_in(&format!("{base}.{name}"), v, 0.0, 150.0).map(|_| ());
    let steer = |v: f64| finite_in(&format!("{base}.steer"), v, -1.0, 1.0).map(|_| ());
    let time =
        |name: &str, v: f64| finite_in(&format!("{base}.{name}"), v, 0.0, 3600.0).map(|_| ());
    match d {
        DriverSpec::Schedule {
            throttle,
            brake,
            steer: st,
            handbrake,
            ..
        } => {
            for (name, pts, lo) in [
                ("throttle", throttle, 0.0),
                ("brake", brake, 0.0),
                ("steer", st, -1.0),
                ("handbrake", handbrake, 0.0),
            ] {
                let path = format!("{base}.schedule.{name}");
                let mut last = f64::NEG_INFINITY;
                for (i, [t, v]) in pts.iter().enumerate() {
                    if !(t.is_finite() && *t > last) {
                        return Err(bad(
                            path,
                            format!("point {i}: times must be finite and strictly increasing"),
                        ));
                    }
                    if !(v.is_finite() && *v >= lo && *v <= 1.0) {
                        return Err(bad(
                            path,
                            format!("point {i}: value {v} is outside [{lo}, 1]"),
                        ));
                    }
                    last = *t;
                }
            }
        }
        DriverSpec::ConstantSpeed {
            speed: s,
            steer: st,
        } => {
            speed("constant_speed.speed", *s)?;
            steer(*st)?;
        }
        DriverSpec::PathFollower {
            speed: s,
            waypoints,
            lookahead,
            ..
        } => {
            speed("path_follower.speed", *s)?;
            positive(&format!("{base}.path_follower.lookahead"), *lookahead, 1e4)?;
            if waypoints.len() < 2 {
                return Err(bad(
                    format!("{base}.path_follower.waypoints"),
                    "at least 2 points [x, y] are needed",
                ));
            }
            for w in waypoints {
                finite_vec(&format!("{base}.path_follower.waypoints"), w)?;
            }
        }
        DriverSpec::SteadyStateCircle {
            radius,
            speed_start,
            speed_rate,
            ..
        } => {
            positive(&format!("{base}.steady_state_circle.radius"), *radius, 1e4)?;
            speed("steady_state_circle.speed_start", *speed_start)?;
            finite_in(
                &format!("{base}.steady_state_circle.speed_rate"),
                *speed_rate,
                0.0,
                10.0,
            )?;
        }
        DriverSpec::StepSteer {
            speed: s,
            steer: st,
            at,
            rise_time,
        } => {
            speed("step_steer.speed", *s)?;
            steer(*st)?;
            time("step_steer.at", *at)?;
            positive(&format!("{base}.step_steer.rise_time"), *rise_time, 10.0)?;
        }
        DriverSpec::JTurn {
            speed: s,
            steer: st,
            at,
            steer_rate,
        } => {
            speed("j_turn.speed", *s)?;
            steer(*st)?;
            time("j_turn.at", *at)?;
            positive(&format!("{base}.j_turn.steer_rate"), *steer_rate, 1000.0)?;
        }
        DriverSpec::Fishhook {
            speed: s,
            steer: st,
            at,
            steer_rate,
            dwell,
            hold,
        } => {
            speed("fishhook.speed", *s)?;
            steer(*st)?;
            time("fishhook.at", *at)?;
            positive(&format!("{base}.fishhook.steer_rate"), *steer_rate, 1000.0)?;
            time("fishhook.dwell", *dwell)?;
            time("fishhook.hold", *hold)?;
        }
        DriverSpec::Braking {
            speed: s,
            at,
            brake,
        } => {
            speed("braking.speed", *s)?;
            time("braking.at", *at)?;
            finite_in(&format!("{base}.braking.brake"), *brake, 0.0, 1.0)?;
        }
        DriverSpec::CoastDown {} => {}
        DriverSpec::Parked { brake, handbrake } => {
            finite_in(&format!("{base}.parked.brake"), *brake, 0.0, 1.0)?;
            finite_in(&format!("{base}.parked.handbrake"), *handbrake, 0.0, 1.0)?;
        }
    }
    Ok(())
}

/// Telemetry rows per second when the file sets no `record_hz` (fewer when `dt` is
/// longer than its period: one row per step).
const DEFAULT_RECORD_HZ: f64 = 50.0;

/// The most steps one run may take (1e8: about 7 minutes of a 240 Hz car per 1e5 s).
const MAX_STEPS: u64 = 100_000_000;

/// The most telemetry one run keeps in memory (bytes), every vehicle's rows together at
/// `size_of::<Sample>()` (784 B) each: 4 GiB, 5.4 million rows (64 cars for 1700 s at
/// the default 50 Hz, or one car for 6.3 h at 240 Hz). A larger run is refused when the
/// file is checked, so it cannot abort on a failed allocation part way through.
pub const MAX_TELEMETRY_BYTES: u64 = 4 << 30;

/// The most memory a recorded run's replay takes (bytes): every vehicle's control at
/// every step, kept as `Controls` and written out (`Prepared::replay_bytes`).
pub const MAX_REPLAY_BYTES: u64 = 4 << 30;

const GIB: f64 = (1u64 << 30) as f64;

/// Telemetry rows of a run: the row at t = 0 and one every `record_every` steps, per
/// vehicle.
fn telemetry_rows(vehicles: usize, steps: u64, record_every: u64) -> u64 {
    (vehicles as u64).saturating_mul(steps / record_every.max(1) + 1)
}

/// Bytes of memory `rows` telemetry rows take.
fn telemetry_bytes_of(rows: u64) -> u64 {
    rows.saturating_mul(std::mem::size_of::<crate::run::Sample>() as u64)
}

impl Prepared {
    /// Bytes of memory the run's telemetry takes (every vehicle's rows; at most
    /// [`MAX_TELEMETRY_BYTES`], which [`crate::load_file`] enforces).
    pub fn telemetry_bytes(&self) -> u64 {
        telemetry_bytes_of(telemetry_rows(
            self.vehicles.len(),
            self.steps,
            self.record_every,
        ))
    }

    /// Bytes of memory recording a replay of the run takes: each vehicle's control at
    /// every step, held as `Controls` and again in the file's bytes.
    pub fn replay_bytes(&self) -> u64 {
        let per_step =
            (std::mem::size_of::<rollcage::Controls>() + rollcage::snapshot::CONTROLS_BYTES) as u64;
        (self.vehicles.len() as u64)
            .saturating_mul(self.steps)
            .saturating_mul(per_step)
    }

    /// `Err` with what to change when recording a replay of this run would take more
    /// than [`MAX_REPLAY_BYTES`].
    pub fn check_replay_size(&self) -> Result<(), String> {
        let bytes = self.replay_bytes();
        if bytes <= MAX_REPLAY_BYTES {
            return Ok(());
        }
        Err(format!(
            "recording a replay of {} vehicle(s) x {} steps would take {:.1} GiB in memory; \
             at most {} GiB: lower duration or raise dt, or run fewer vehicles",
            self.vehicles.len(),
            self.steps,
            bytes as f64 / GIB,
            MAX_REPLAY_BYTES as f64 / GIB
        ))
    }
}

pub(crate) fn prepare(scenario: Scenario, base_dir: &Path) -> Result<Prepared, Invalid> {
    let duration = positive("duration", scenario.duration, 3600.0)?;
    let dt = positive("dt", scenario.dt, rollcage::MAX_TIME_STEP)?;
    if dt < rollcage::MIN_TIME_STEP {
        return Err(bad(
            "dt",
            format!("{dt} must be >= {} s", rollcage::MIN_TIME_STEP),
        ));
    }
    // Unset, the rate is 50 Hz, or one row per step when the step is longer than that:
    // a default must never be refused for a `dt` the file is allowed to have.
    let record_hz = match scenario.record_hz {
        Some(hz) => {
            // 1/dt itself is allowed, so the bound has a little room for rounding; the
            // message gives 1/dt as the file's reader would write it.
            let most = 1.0 / dt;
            if !(hz.is_finite() && hz > 0.0 && hz <= most + 1e-9) {
                let shown = (most * 1e6).round() / 1e6;
                return Err(bad(
                    "record_hz",
                    format!("{hz} must be > 0 and <= 1 / dt = {shown} Hz"),
                ));
            }
            hz
        }
        None => DEFAULT_RECORD_HZ.min(1.0 / dt),
    };
    let steps = (duration / dt).round().max(1.0) as u64;
    if steps > MAX_STEPS {
        return Err(bad(
            "dt",
            format!("duration / dt = {steps} steps; at most {MAX_STEPS}"),
        ));
    }
    let record_every = ((1.0 / record_hz) / dt).round().max(1.0) as u64;
    if scenario.vehicles.is_empty() {
        return Err(bad("vehicles", "at least one [[vehicles]] entry is needed"));
    }
    if scenario.vehicles.len() > 64 {
        return Err(bad("vehicles", "at most 64 vehicles"));
    }
    // A run keeps every row in memory: refused here, with what to change, rather than
    // aborting on a failed allocation part way through the run.
    let rows = telemetry_rows(scenario.vehicles.len(), steps, record_every);
    let bytes = telemetry_bytes_of(rows);
    if bytes > MAX_TELEMETRY_BYTES {
        return Err(bad(
            "record_hz",
            format!(
                "{} vehicle(s) x {} rows ({duration} s at {record_hz} Hz) would keep {rows} \
                 telemetry rows, {:.1} GiB in memory; at most {} GiB: lower record_hz or \
                 duration, or run fewer vehicles",
                scenario.vehicles.len(),
                rows / scenario.vehicles.len() as u64,
                bytes as f64 / GIB,
                MAX_TELEMETRY_BYTES as f64 / GIB
            ),
        ));
    }
    let (terrain, extent) = build_terrain(&scenario.terrain, base_dir)?;
    let mut vehicles = Vec::new();
    for (k, v) in scenario.vehicles.iter().enumerate() {
        let in_vehicle = |mut e: Invalid| {
            e.vehicle = Some(k);
            e
        };
        let params = params_for(v, k).map_err(in_vehicle)?;
        check_driver(&v.driver, &format!("vehicles[{k}].driver")).map_err(in_vehicle)?;
        let s = &v.start;
        let base = format!("vehicles[{k}].start");
        let x = finite_in(&format!("{base}.x"), s.x, -1e6, 1e6).map_err(in_vehicle)?;
        let y = finite_in(&format!("{base}.y"), s.y, -1e6, 1e6).map_err(in_vehicle)?;
        let yaw =
            finite_in(&format!("{base}.yaw_deg"), s.yaw_deg, -1e4, 1e4).map_err(in_vehicle)?;
        let lift = finite_in(&format!("{base}.lift"), s.lift, 0.0, 1e3).map_err(in_vehicle)?;
        let speed = match s.speed.or(v.driver.nominal_speed()) {
            Some(sp) => {
                finite_in(&format!("{base}.speed"), sp, -150.0, 150.0).map_err(in_vehicle)?
            }
            None => 0.0,
        };
        vehicles.push(PreparedVehicle {
            name: v.name.clone().unwrap_or_else(|| format!("car{k}")),
            params,
            start: [x, y, yaw.to_radians(), lift],
            speed,
            driver: v.driver.clone(),
        });
    }
    Ok(Prepared {
        scenario,
        terrain,
        vehicles,
        steps,
        record_every,
        extent,
    })
}
