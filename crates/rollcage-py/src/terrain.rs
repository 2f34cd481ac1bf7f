//! `Terrain` (immutable, shared through an `Arc` with every batch built on it) and
//! `FrictionMap`.

use std::sync::Arc;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyTuple};
use rollcage::{
    scenes, snapshot, FrictionMap, Ground, Heightfield, Plane, Primitive, Quat, Surface, Terrain,
    TriangleMesh, Vec3,
};

use crate::arrays::{grid_f64, grid_i64, leading_len, with_out, with_rows};

/// A ray's hit as Python sees it: distance (m), point (m), unit normal, Kf.
type RayHit = (f64, (f64, f64, f64), (f64, f64, f64), f64);
use crate::errors::value_err;
use crate::guard;

/// A surface from a name (`asphalt`, `wet_asphalt`, `gravel`, `grass`, `snow`, `ice`) or
/// a friction constant Kf in [0, 1].
pub(crate) fn parse_surface(v: &Bound<'_, PyAny>, name: &str) -> PyResult<Surface> {
    if let Ok(s) = v.extract::<String>() {
        return Surface::by_name(&s).ok_or_else(|| {
            PyValueError::new_err(format!(
                "`{name}`: unknown surface {s:?}; surfaces: {}",
                Surface::STANDARD.map(|s| s.name).join(", ")
            ))
        });
    }
    let kf = v.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(format!(
            "`{name}` must be a surface name or a friction constant in [0, 1], got {v}"
        ))
    })?;
    if !(0.0..=1.0).contains(&kf) {
        return Err(PyValueError::new_err(format!(
            "`{name}`: friction {kf} is outside [0, 1]"
        )));
    }
    Ok(Surface {
        name: "custom",
        friction: kf,
    })
}

/// Which surface lies where: a grid of palette indices over the world XY plane (the
/// core's `FrictionMap`). `cells[j, i]` (shape (ny, nx), integers) covers world
/// `[x0 + i c, x0 + (i+1) c] x [y0 + j c, y0 + (j+1) c]` with `c = cell_size` (m) and
/// `(x0, y0) = origin` (m); outside the grid the `outside` palette entry applies.
/// `palette` lists surface names or friction constants Kf in [0, 1]; default the
/// standard palette (0 asphalt, 1 wet_asphalt, 2 gravel, 3 grass, 4 snow, 5 ice).
#[pyclass(name = "FrictionMap", module = "rollcage")]
#[derive(Clone)]
pub struct PyFrictionMap {
    pub(crate) inner: FrictionMap,
}

#[pymethods]
impl PyFrictionMap {
    #[new]
    // text_signature: PyO3 renders tuple defaults as `...`; this keeps the real ones in
    // `inspect.signature` (and so in stubtest's check of `_rollcage.pyi`).
    #[pyo3(
        signature = (cells, cell_size, origin = (0.0, 0.0), palette = None, outside = 0),
        text_signature = "(cells, cell_size, origin=(0.0, 0.0), palette=None, outside=0)"
    )]
    fn new(
        cells: &Bound<'_, PyAny>,
        cell_size: f64,
        origin: (f64, f64),
        palette: Option<Vec<Bound<'_, PyAny>>>,
        outside: i64,
    ) -> PyResult<Self> {
        let (idx, ny, nx) = grid_i64(cells, "cells")?;
        let mut bytes = Vec::with_capacity(idx.len());
        for (k, &i) in idx.iter().enumerate() {
            let b = u8::try_from(i).map_err(|_| {
                PyValueError::new_err(format!(
                    "`cells`: entry {k} is {i}, outside the palette index range [0, 255]"
                ))
            })?;
            bytes.push(b);
        }
        let palette = match palette {
            None => Surface::STANDARD.to_vec(),
            Some(list) => list
                .iter()
                .enumerate()
                .map(|(k, s)| parse_surface(s, &format!("palette[{k}]")))
                .collect::<PyResult<Vec<_>>>()?,
        };
        let outside = u8::try_from(outside).map_err(|_| {
            PyValueError::new_err(format!("`outside` {outside} is not in [0, 255]"))
        })?;
        let inner = FrictionMap {
            origin: [origin.0, origin.1],
            cell_size,
            nx,
            ny,
            cells: bytes,
            palette,
            outside,
        };
        inner.validate().map_err(value_err)?;
        Ok(PyFrictionMap { inner })
    }

    /// A grid of `nx` x `ny` cells of `cell_size` (m) from `origin` (m) over the
    /// standard palette, every cell asphalt; paint with `paint_rect`.
    #[staticmethod]
    #[pyo3(
        signature = (nx, ny, cell_size, origin = (0.0, 0.0)),
        text_signature = "(nx, ny, cell_size, origin=(0.0, 0.0))"
    )]
    fn standard(nx: usize, ny: usize, cell_size: f64, origin: (f64, f64)) -> PyResult<Self> {
        if nx.checked_mul(ny).is_none_or(|n| n > 1 << 28) {
            return Err(PyValueError::new_err("friction map: nx * ny is too large"));
        }
        let inner =
            FrictionMap::standard([origin.0, origin.1], cell_size, nx, ny).map_err(value_err)?;
        Ok(PyFrictionMap { inner })
    }

    /// Sets every cell whose centre lies in world [x0, x1] x [y0, y1] (m) to palette
    /// index `index`.
    fn paint_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, index: i64) -> PyResult<()> {
        let Some(index) = u8::try_from(index)
            .ok()
            .filter(|&i| (i as usize) < self.inner.palette.len())
        else {
            return Err(PyValueError::new_err(format!(
                "`index` {index} is not in the palette (size {})",
                self.inner.palette.len()
            )));
        };
        self.inner.paint_rect(x0, y0, x1, y1, index);
        Ok(())
    }

    /// (surface name, Kf) under world (x, y) (m).
    fn surface_at(&self, x: f64, y: f64) -> (&'static str, f64) {
        let s = self.inner.surface_at(x, y);
        (s.name, s.friction)
    }

    /// Grid shape (ny, nx).
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.ny, self.inner.nx)
    }
}

/// The ground vehicles drive on (the core's `Terrain`): a plane or a heightfield, solid
/// primitives (ramps, boxes) on top, and a friction map. Immutable: the `with_*`
/// methods return a new terrain. World frame Z up, metres.
#[pyclass(name = "Terrain", module = "rollcage", frozen)]
#[derive(Clone)]
pub struct PyTerrain {
    pub(crate) inner: Arc<Terrain>,
}

impl PyTerrain {
    fn wrap(t: Terrain) -> Self {
        PyTerrain { inner: Arc::new(t) }
    }
}

#[pymethods]
impl PyTerrain {
    /// The terrain as bytes (the core's `snapshot::terrain_to_bytes`: versioned and
    /// checksummed, every number as its IEEE-754 bits), for saving it beside a vehicle
    /// or batch snapshot. `Terrain.from_bytes` gives it back equal.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &snapshot::terrain_to_bytes(&self.inner))
    }

    /// A terrain read from `to_bytes`. Cut, changed or foreign bytes raise `ValueError`.
    #[staticmethod]
    fn from_bytes(data: PyBackedBytes) -> PyResult<Self> {
        guard(|| {
            snapshot::terrain_from_bytes(&data)
                .map(PyTerrain::wrap)
                .map_err(|e| value_err(format!("`data`: {e}")))
        })
    }

    /// Pickle support: through `to_bytes` / `from_bytes`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let from_bytes = py.get_type::<PyTerrain>().getattr("from_bytes")?;
        let args = PyTuple::new(py, [self.to_bytes(py)])?;
        PyTuple::new(py, [from_bytes, args.into_any()])
    }

    /// Horizontal ground at `height` (m) of one `surface` (name or Kf).
    #[staticmethod]
    #[pyo3(signature = (height = 0.0, surface = None))]
    fn flat(height: f64, surface: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        if !height.is_finite() {
            return Err(PyValueError::new_err("`height` must be finite"));
        }
        let mut t = Terrain::plane(Plane::horizontal(height)).map_err(value_err)?;
        if let Some(s) = surface {
            t = t
                .with_surface(parse_surface(s, "surface")?)
                .map_err(value_err)?;
        }
        Ok(Self::wrap(t))
    }

    /// The infinite plane through `point` (m) with upward `normal` (normalised here; its
    /// z component must be > 0).
    #[staticmethod]
    #[pyo3(
        signature = (normal, point = [0.0, 0.0, 0.0], surface = None),
        text_signature = "(normal, point=(0.0, 0.0, 0.0), surface=None)"
    )]
    fn plane(
        normal: [f64; 3],
        point: [f64; 3],
        surface: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let n = Vec3::from_array(normal);
        let p = Vec3::from_array(point);
        if !(n.is_finite() && p.is_finite() && n.length() > 1e-12 && n.z > 0.0) {
            return Err(PyValueError::new_err(
                "`normal` must be finite with z > 0 and `point` finite",
            ));
        }
        let mut t = Terrain::plane(Plane::from_point_normal(p, n)).map_err(value_err)?;
        if let Some(s) = surface {
            t = t
                .with_surface(parse_surface(s, "surface")?)
                .map_err(value_err)?;
        }
        Ok(Self::wrap(t))
    }

    /// A plane through the origin rising by `angle` (rad, [0, pi/2)) towards the compass
    /// direction `heading` (rad from +x towards +y).
    #[staticmethod]
    #[pyo3(signature = (angle, heading = 0.0, surface = None))]
    fn slope(angle: f64, heading: f64, surface: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        if !((0.0..0.5 * std::f64::consts::PI).contains(&angle) && heading.is_finite()) {
            return Err(PyValueError::new_err(
                "`angle` must be in [0, pi/2) rad and `heading` finite",
            ));
        }
        let mut t = Terrain::plane(Plane::slope(angle, heading)).map_err(value_err)?;
        if let Some(s) = surface {
            t = t
                .with_surface(parse_surface(s, "surface")?)
                .map_err(value_err)?;
        }
        Ok(Self::wrap(t))
    }

    /// A heightfield from `heights` shaped (ny, nx) (m, at least 2 x 2): sample
    /// `heights[j, i]` sits at world `(origin[0] + i * cell_size, origin[1] + j *
    /// cell_size)`, two triangles per cell; outside the grid there is no ground.
    /// `friction`: a `FrictionMap`, a surface name or a Kf; default asphalt.
    #[staticmethod]
    #[pyo3(
        signature = (heights, cell_size, origin = (0.0, 0.0), friction = None),
        text_signature = "(heights, cell_size, origin=(0.0, 0.0), friction=None)"
    )]
    fn heightfield(
        heights: &Bound<'_, PyAny>,
        cell_size: f64,
        origin: (f64, f64),
        friction: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (h, ny, nx) = grid_f64(heights, "heights")?;
        let hf = Heightfield::new(nx, ny, cell_size, [origin.0, origin.1], h).map_err(value_err)?;
        let t = Terrain::heightfield(hf);
        Ok(Self::wrap(apply_friction(t, friction)?))
    }

    /// A triangle mesh (bridges, overhangs, walls): `vertices` shaped (V, 3) (x, y, z in
    /// m, world, Z up) and `triangles` shaped (T, 3) of vertex indices, counter-clockwise
    /// seen from the side the ground faces. Each triangle is solid behind it to
    /// `thickness` (m, > 0): leave more clearance than that under a single-sided sheet,
    /// or close it with a bottom face. `friction`: a `FrictionMap`, a surface name or a
    /// Kf (by world x, y); default asphalt. Or each triangle its own surface:
    /// `surfaces` (T,) indices into `palette` (a list of surface names or Kf values).
    #[staticmethod]
    #[pyo3(
        signature = (vertices, triangles, thickness = rollcage::terrain::DEFAULT_MESH_THICKNESS, friction = None, surfaces = None, palette = None),
        text_signature = "(vertices, triangles, thickness=1.0, friction=None, surfaces=None, palette=None)"
    )]
    fn mesh(
        vertices: &Bound<'_, PyAny>,
        triangles: &Bound<'_, PyAny>,
        thickness: f64,
        friction: Option<&Bound<'_, PyAny>>,
        surfaces: Option<&Bound<'_, PyAny>>,
        palette: Option<Vec<Bound<'_, PyAny>>>,
    ) -> PyResult<Self> {
        let (v, nv, cv) = grid_f64(vertices, "vertices")?;
        let (t, nt, ct) = grid_i64(triangles, "triangles")?;
        for (c, n, name) in [(cv, nv, "vertices"), (ct, nt, "triangles")] {
            if c != 3 {
                return Err(PyValueError::new_err(format!(
                    "`{name}` must be shaped ({}, 3), got ({n}, {c})",
                    if name == "vertices" { "V" } else { "T" }
                )));
            }
        }
        let vertices = v
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        let mut tris = Vec::with_capacity(nt);
        for (k, c) in t.chunks_exact(3).enumerate() {
            let mut tri = [0u32; 3];
            for (o, &i) in tri.iter_mut().zip(c) {
                *o = u32::try_from(i).map_err(|_| {
                    PyValueError::new_err(format!(
                        "`triangles`: triangle {k} names vertex {i}, but there are {nv} vertices"
                    ))
                })?;
            }
            tris.push(tri);
        }
        let mut mesh =
            guard(|| TriangleMesh::with_thickness(vertices, tris, thickness).map_err(value_err))?;
        match (surfaces, palette) {
            (None, None) => {}
            (Some(of), Some(palette)) => {
                if friction.is_some() {
                    return Err(PyValueError::new_err(
                        "give `friction` or `surfaces` with `palette`, not both",
                    ));
                }
                let palette = palette
                    .iter()
                    .enumerate()
                    .map(|(k, p)| parse_surface(p, &format!("palette[{k}]")))
                    .collect::<PyResult<Vec<_>>>()?;
                let of = crate::arrays::indices(of, "surfaces")?
                    .into_iter()
                    .enumerate()
                    .map(|(k, i)| {
                        u8::try_from(i).map_err(|_| {
                            PyValueError::new_err(format!(
                                "`surfaces`: triangle {k} names surface {i}, not in 0..=255"
                            ))
                        })
                    })
                    .collect::<PyResult<Vec<_>>>()?;
                mesh = mesh.with_surfaces(palette, of).map_err(value_err)?;
            }
            _ => {
                return Err(PyValueError::new_err(
                    "`surfaces` and `palette` go together",
                ))
            }
        }
        Ok(Self::wrap(apply_friction(Terrain::mesh(mesh), friction)?))
    }

    /// A triangle-mesh ground from a Wavefront OBJ file, read as a scenario's
    /// `[terrain.ground.mesh]` reads it: `up` the file's up axis (`"z"` or `"y"`, the
    /// latter for most game engines' and Blender's exports), then `scale` (> 0) and
    /// `offset` (m, world). `materials` maps the file's `usemtl` names to surface names
    /// (a material already named like a surface is that surface); every other face is
    /// on `surface` (name or Kf, default asphalt). Each triangle is solid behind it to
    /// `thickness` (m, > 0).
    #[staticmethod]
    #[pyo3(
        signature = (path, up = "z", scale = 1.0, offset = (0.0, 0.0, 0.0), thickness = rollcage::terrain::DEFAULT_MESH_THICKNESS, materials = None, surface = None),
        text_signature = "(path, up='z', scale=1.0, offset=(0.0, 0.0, 0.0), thickness=1.0, materials=None, surface=None)"
    )]
    #[allow(clippy::too_many_arguments)] // the Python signature's keywords
    fn from_obj(
        path: std::path::PathBuf,
        up: &str,
        scale: f64,
        offset: (f64, f64, f64),
        thickness: f64,
        materials: Option<std::collections::BTreeMap<String, String>>,
        surface: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let up = match up {
            "z" => rollcage_scenario::spec::UpAxis::Z,
            "y" => rollcage_scenario::spec::UpAxis::Y,
            other => {
                return Err(PyValueError::new_err(format!(
                    "`up` must be \"z\" or \"y\", got {other:?}"
                )))
            }
        };
        if !path.is_file() {
            return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
                "no OBJ file at {}",
                path.display()
            )));
        }
        let surface = match surface {
            Some(s) => parse_surface(s, "surface")?,
            None => Surface::ASPHALT,
        };
        let spec = rollcage_scenario::spec::MeshSpec {
            file: path.to_string_lossy().into_owned(),
            up,
            scale,
            offset: [offset.0, offset.1, offset.2],
            thickness,
            materials: materials.unwrap_or_default(),
        };
        let terrain = guard(|| {
            rollcage_scenario::terrain_from_obj(&spec, std::path::Path::new(""), surface)
                .map_err(value_err)
        })?;
        Ok(Self::wrap(terrain))
    }

    /// Gentle sine hills (the core's `scenes::hills`): `samples` x `samples` heights over
    /// a square of side `size` (m) centred on the origin, about +-`amplitude` (m).
    #[staticmethod]
    #[pyo3(signature = (samples = 256, size = 512.0, amplitude = 2.0))]
    fn hills(samples: usize, size: f64, amplitude: f64) -> PyResult<Self> {
        let ok = (2..=4096).contains(&samples)
            && size > 0.0
            && size.is_finite()
            && amplitude.is_finite();
        if !ok {
            return Err(PyValueError::new_err(
                "hills: `samples` in [2, 4096], `size` finite and > 0, `amplitude` finite",
            ));
        }
        guard(|| Ok(Self::wrap(scenes::hills(samples, size, amplitude))))
    }

    /// A canonical scene by name (`Terrain.SCENES`: flat, hills, slope15, ramp_jump,
    /// demo, overpass), shared with the Rust tests, the CLI and the viewer.
    #[staticmethod]
    fn scene(name: &str) -> PyResult<Self> {
        guard(|| {
            scenes::by_name(name).map(Self::wrap).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "unknown scene {name:?}; scenes: {}",
                    scenes::NAMES.join(", ")
                ))
            })
        })
    }

    /// Names accepted by `Terrain.scene`.
    #[classattr]
    const SCENES: [&'static str; 6] = scenes::NAMES;

    /// This terrain plus a ramp: low edge centred on `start` (m), climbing towards
    /// `heading` (rad) `height` (m) over `length` (m), `width` (m) across.
    #[pyo3(signature = (start, heading, length, width, height, surface = None))]
    fn with_ramp(
        &self,
        start: [f64; 3],
        heading: f64,
        length: f64,
        width: f64,
        height: f64,
        surface: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = surface_or_asphalt(surface)?;
        let p = Primitive::ramp(Vec3::from_array(start), heading, length, width, height, s)
            .map_err(value_err)?;
        Ok(Self::wrap((*self.inner).clone().with_primitive(p)))
    }

    /// This terrain plus a box: `center` (m), `half_extents` (m, each > 0), rotated by
    /// `yaw` (rad about world z) or by `rotation`, a unit quaternion [x, y, z, w].
    #[pyo3(signature = (center, half_extents, yaw = 0.0, rotation = None, surface = None))]
    fn with_box(
        &self,
        center: [f64; 3],
        half_extents: [f64; 3],
        yaw: f64,
        rotation: Option<[f64; 4]>,
        surface: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = surface_or_asphalt(surface)?;
        let q = match rotation {
            Some(r) => {
                let q = Quat::from_array(r);
                if !(q.is_finite() && r.iter().map(|c| c * c).sum::<f64>() > 1e-24) {
                    return Err(PyValueError::new_err(
                        "`rotation` must be a finite non-zero quaternion [x, y, z, w]",
                    ));
                }
                q.normalize()
            }
            None => Quat::from_axis_angle(Vec3::Z, yaw),
        };
        let p = Primitive::cuboid(
            Vec3::from_array(center),
            Vec3::from_array(half_extents),
            q,
            s,
        )
        .map_err(value_err)?;
        Ok(Self::wrap((*self.inner).clone().with_primitive(p)))
    }

    /// This terrain with one surface (name or Kf) everywhere on the ground.
    fn with_surface(&self, surface: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s = parse_surface(surface, "surface")?;
        Ok(Self::wrap(
            (*self.inner).clone().with_surface(s).map_err(value_err)?,
        ))
    }

    /// This terrain with `friction_map`.
    fn with_friction_map(&self, friction_map: &PyFrictionMap) -> PyResult<Self> {
        let t = (*self.inner)
            .clone()
            .with_friction_map(friction_map.inner.clone())
            .map_err(value_err)?;
        Ok(Self::wrap(t))
    }

    /// Height of the top surface under world (x, y) (m), or None where there is no
    /// ground.
    fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        self.inner.height_at(x, y)
    }

    /// (height m, unit normal (nx, ny, nz), Kf) of the top surface under (x, y), or None.
    fn sample(&self, x: f64, y: f64) -> Option<(f64, (f64, f64, f64), f64)> {
        self.inner
            .sample(x, y)
            .map(|s| (s.height, (s.normal.x, s.normal.y, s.normal.z), s.friction))
    }

    /// The first ground or primitive the ray from `origin` (m, world) along `direction`
    /// (world, any length > 1e-9) meets within `max_distance` (m, (0, 1e4]):
    /// (distance m, point (x, y, z) m, unit normal, Kf), the distance 0 where the
    /// origin is inside a solid; None where it meets nothing. ValueError for a
    /// non-finite origin, a bad direction or distance.
    fn raycast(
        &self,
        origin: (f64, f64, f64),
        direction: (f64, f64, f64),
        max_distance: f64,
    ) -> PyResult<Option<RayHit>> {
        let o = Vec3::new(origin.0, origin.1, origin.2);
        let d = Vec3::new(direction.0, direction.1, direction.2);
        let unit = rollcage::rangefinder::checked_ray(o, d, max_distance)
            .map_err(|e| value_err(rollcage::rangefinder::ray_argument_error(&e)))?;
        Ok(
            rollcage::rangefinder::first_hit(&self.inner, o, unit, max_distance).map(|h| {
                let v = |v: Vec3| (v.x, v.y, v.z);
                (h.distance, v(h.point), v(h.normal), h.friction)
            }),
        )
    }

    /// Heights (m) under many points: `xy` shaped (M, 2) (m, world) -> (M,), NaN where
    /// there is no ground. `out=`: a float64 (M,) array to fill instead.
    #[pyo3(signature = (xy, out = None))]
    fn heights_at<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = leading_len(xy);
        with_rows(xy, "xy", m, 2, false, "[x, y]", |pts| {
            with_out(py, out, m, 1, true, |o| {
                for (h, p) in o.iter_mut().zip(pts.chunks_exact(2)) {
                    *h = self.inner.height_at(p[0], p[1]).unwrap_or(f64::NAN);
                }
                Ok(())
            })
        })
    }

    /// "plane", "heightfield", "mesh" or "none".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner.ground() {
            Ground::None => "none",
            Ground::Plane(_) => "plane",
            Ground::Heightfield(_) => "heightfield",
            Ground::Mesh(_) => "mesh",
        }
    }

    /// World (x_min, y_min, x_max, y_max) (m) of a heightfield's grid or a mesh's
    /// vertices; None for a plane.
    #[getter]
    fn extent(&self) -> Option<(f64, f64, f64, f64)> {
        match self.inner.ground() {
            Ground::Heightfield(h) => {
                let o = h.origin();
                let e = h.extent();
                Some((o[0], o[1], o[0] + e[0], o[1] + e[1]))
            }
            Ground::Mesh(m) => Some(m.vertices().iter().fold(
                (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
                |(a, b, c, d), v| (a.min(v.x), b.min(v.y), c.max(v.x), d.max(v.y)),
            )),
            _ => None,
        }
    }

    /// Number of primitives (ramps, boxes).
    #[getter]
    fn primitive_count(&self) -> usize {
        self.inner.primitives().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Terrain(kind='{}', primitives={})",
            self.kind(),
            self.primitive_count()
        )
    }
}

fn surface_or_asphalt(s: Option<&Bound<'_, PyAny>>) -> PyResult<Surface> {
    s.map_or(Ok(Surface::ASPHALT), |s| parse_surface(s, "surface"))
}

fn apply_friction(t: Terrain, friction: Option<&Bound<'_, PyAny>>) -> PyResult<Terrain> {
    match friction {
        None => Ok(t),
        Some(f) => {
            if let Ok(map) = f.extract::<PyRef<'_, PyFrictionMap>>() {
                t.with_friction_map(map.inner.clone()).map_err(value_err)
            } else {
                t.with_surface(parse_surface(f, "friction")?)
                    .map_err(value_err)
            }
        }
    }
}
