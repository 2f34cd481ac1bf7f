//! `rollcage view`: a scenario as the 3D viewer loads it (`?scenario=FILE.json`): the
//! terrain as a heightfield (a plane is sampled on a grid, which reproduces it exactly,
//! being linear) or as a triangle mesh (`rc_world_create_mesh`, with its friction
//! patches through `rc_world_set_surface_map`), per-vertex surfaces with the terrain's palette, the primitives, and each
//! vehicle's start and parameters as the C ABI's `RcParams` memory image. The viewer
//! builds the world through `rc_world_create_heightfield`, so what it drives is the
//! scenario's terrain, not a look-alike.

use rollcage::terrain::Ground;
use rollcage_ffi::{RcParams, RcPrimitive};
use rollcage_scenario::Prepared;
use serde_json::json;

/// Format tag and version the viewer checks.
pub const FORMAT: &str = "rollcage-viewer-scenario";
/// Bumped when a field changes meaning. Version 2: a heightfield's `heights` and
/// `surfaces` are base64 strings of their bytes (little-endian `f64`s, `u8`s) instead of
/// JSON arrays: a 2049 x 2049 grid took 91 MB of decimal numbers.
pub const VERSION: u32 = 2;

/// Vertices along each axis when a plane is sampled (at most), and the margin around
/// the scenario's extent (m).
const PLANE_SAMPLES: usize = 257;
const PLANE_MARGIN: f64 = 60.0;

/// The viewer's JSON for `p`, or why it cannot be shown.
pub fn scenario_json(p: &Prepared) -> Result<serde_json::Value, String> {
    let t = &p.terrain;
    let (origin, cell, nx, ny, heights) = match t.ground() {
        Ground::Heightfield(h) => (
            h.origin(),
            h.cell_size(),
            h.nx(),
            h.ny(),
            h.heights().to_vec(),
        ),
        Ground::Plane(plane) => {
            // A square over the plotted extent (or the starts) plus a margin.
            let [x0, y0, x1, y1] = p.extent.unwrap_or_else(|| {
                let xs = p.vehicles.iter().map(|v| v.start[0]);
                let ys = p.vehicles.iter().map(|v| v.start[1]);
                let (lx, hx) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
                let (ly, hy) = ys.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
                [lx, ly, hx, hy]
            });
            let side = (x1 - x0).max(y1 - y0) + 2.0 * PLANE_MARGIN;
            let cell = (side / (PLANE_SAMPLES - 1) as f64).max(1.0);
            let n = ((side / cell).ceil() as usize + 1).max(2);
            let origin = [
                0.5 * (x0 + x1) - 0.5 * cell * (n - 1) as f64,
                0.5 * (y0 + y1) - 0.5 * cell * (n - 1) as f64,
            ];
            let mut heights = Vec::with_capacity(n * n);
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = (origin[0] + i as f64 * cell, origin[1] + j as f64 * cell);
                    heights.push(plane.height_at(x, y).ok_or_else(|| {
                        "the ground plane is vertical: the viewer needs a height everywhere"
                            .to_string()
                    })?);
                }
            }
            (origin, cell, n, n, heights)
        }
        Ground::None => {
            return Err("the scenario has no ground: the viewer draws a heightfield".into())
        }
        Ground::Mesh(m) => return mesh_json(p, m),
    };
    // Per-vertex indices into the terrain's own palette, which travels with them.
    let map = t.friction_map();
    let mut surfaces = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (origin[0] + i as f64 * cell, origin[1] + j as f64 * cell);
            surfaces.push(map.surface_index_at(x, y));
        }
    }
    let palette: Vec<_> = map
        .palette
        .iter()
        .map(|s| json!({"name": s.name, "friction": s.friction}))
        .collect();
    Ok(json!({
        "format": FORMAT,
        "version": VERSION,
        "name": p.scenario.name,
        "terrain": {
            "origin": origin, "cell_size": cell, "nx": nx, "ny": ny,
            "heights": base64(heights.iter().flat_map(|h| h.to_le_bytes())),
            "surfaces": base64(surfaces.iter().copied()),
            "palette": palette,
            "primitives": primitives_json(p),
        },
        "vehicles": vehicles_json(p),
        "vehicle_contact": p.scenario.vehicle_contact,
    }))
}

/// A scenario on a triangle mesh: the terrain carries `mesh` (flat vertex coordinates,
/// three indices per triangle, the thickness and, when the triangles have their own,
/// each one's palette index) for `rc_world_create_mesh`, the palette (or the one
/// surface), and an empty grid. Friction patches on a mesh without surfaces of its own
/// travel as `surface_map` (the friction map's grid, cells and `outside` index, over
/// the palette) for `rc_world_set_surface_map`; a mesh with its own surfaces has them
/// everywhere, so patches under it change nothing and are left out.
fn mesh_json(p: &Prepared, m: &rollcage::TriangleMesh) -> Result<serde_json::Value, String> {
    let map = p.terrain.friction_map();
    let first = map.cells.first().copied().unwrap_or(map.outside);
    let patched = map.cells.iter().any(|&c| c != first) || map.outside != first;
    // The triangles' own surfaces with their palette, the map's palette under its
    // cells, or the one surface.
    let (palette, surfaces): (Vec<_>, Option<&[u8]>) = match m.surfaces() {
        Some((palette, of)) => (palette.to_vec(), Some(of)),
        None if patched => (map.palette.clone(), None),
        None => (vec![map.palette[first as usize]], None),
    };
    let palette: Vec<_> = palette
        .iter()
        .map(|s| json!({"name": s.name, "friction": s.friction}))
        .collect();
    let vertices: Vec<f64> = m.vertices().iter().flat_map(|v| v.to_array()).collect();
    let indices: Vec<u32> = m.triangles().iter().flatten().copied().collect();
    let mut mesh = json!({"vertices": vertices, "indices": indices, "thickness": m.thickness()});
    if let Some(of) = surfaces {
        mesh["surfaces"] = json!(of);
    }
    let mut terrain = json!({
        "origin": [0.0, 0.0], "cell_size": 1.0, "nx": 0, "ny": 0,
        "heights": "", "surfaces": "",
        "palette": palette,
        "primitives": primitives_json(p),
        "mesh": mesh,
    });
    if patched && surfaces.is_none() {
        terrain["surface_map"] = json!({
            "origin": map.origin, "cell_size": map.cell_size, "nx": map.nx, "ny": map.ny,
            "cells": map.cells, "outside": map.outside,
        });
    }
    Ok(json!({
        "format": FORMAT,
        "version": VERSION,
        "name": p.scenario.name,
        "terrain": terrain,
        "vehicles": vehicles_json(p),
        "vehicle_contact": p.scenario.vehicle_contact,
    }))
}

/// The terrain's primitives in the C ABI's `RcPrimitive` layout.
fn primitives_json(p: &Prepared) -> Vec<serde_json::Value> {
    p.terrain
        .primitives()
        .iter()
        .map(|q| {
            let c = RcPrimitive::from_primitive(q);
            json!({"kind": c.kind, "position": c.position, "rotation": c.rotation,
                   "size": c.size, "friction": c.friction})
        })
        .collect()
}

/// Each vehicle's name, start, speed and parameters as the `RcParams` memory image.
fn vehicles_json(p: &Prepared) -> Vec<serde_json::Value> {
    p.vehicles
        .iter()
        .map(|v| {
            let (f64s, u32s) = RcParams::from_params(&v.params).to_words();
            json!({"name": v.name, "start": v.start, "speed": v.speed,
                   "params_f64": f64s.to_vec(), "params_u32": u32s.to_vec()})
        })
        .collect()
}

/// `bytes` in base64 (RFC 4648's standard alphabet, padded with `=`), as the browser's
/// `atob` reads it: 4 characters per 3 bytes, against about 19 for each `f64` written
/// as a decimal number.
fn base64(bytes: impl Iterator<Item = u8>) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let bytes: Vec<u8> = bytes.collect();
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let byte = |k: usize| u32::from(chunk.get(k).copied().unwrap_or(0));
        let n = (byte(0) << 16) | (byte(1) << 8) | byte(2);
        for k in 0..4 {
            out.push(if k <= chunk.len() {
                ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::base64;

    #[test]
    fn base64_matches_the_rfc_4648_test_vectors() {
        // RFC 4648, section 10.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.bytes()), coded, "{plain:?}");
        }
    }
}
