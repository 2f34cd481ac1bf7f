//! Wavefront OBJ import for triangle-mesh ground: the `v` (vertex), `f` (face) and
//! `usemtl` (material) lines, faces of more than three corners split into a fan from
//! their first corner. Texture coordinates, normals and groups are read past (`f 1/2/3`
//! takes the 1); a material is kept as its name, for the scenario to map to a surface.

use std::path::Path;

use rollcage::Vec3;

/// The most vertices or triangles a file may give: bounds memory on hostile files.
pub const MAX_ELEMENTS: usize = 1 << 24;

/// The vertices and triangles of an OBJ file, as written (no axis change, no scale).
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMesh {
    /// Vertex positions, in file order.
    pub vertices: Vec<Vec3>,
    /// Triangles as indices into `vertices`, in file order, each face's corners in the
    /// file's winding.
    pub triangles: Vec<[u32; 3]>,
    /// Material names in the order the file first uses them (`usemtl`).
    pub materials: Vec<String>,
    /// Per triangle: its index in `materials`, or `None` before any `usemtl`.
    pub triangle_materials: Vec<Option<u32>>,
}

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<ObjMesh, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
    parse_obj(&text)
}

/// Parses OBJ text; an error names the line (1-based) and what is wrong there.
pub fn parse_obj(text: &str) -> Result<ObjMesh, String> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut materials: Vec<String> = Vec::new();
    let mut triangle_materials = Vec::new();
    let mut current: Option<u32> = None;
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let w = words
                        .next()
                        .ok_or_else(|| format!("line {line}: a vertex needs x, y and z"))?;
                    *slot = w
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            format!(
                                "line {line}: coordinate {} of the vertex, {w:?}, is not a finite number",
                                k + 1
                            )
                        })?;
                }
                if vertices.len() == MAX_ELEMENTS {
                    return Err(format!("line {line}: more than {MAX_ELEMENTS} vertices"));
                }
                vertices.push(Vec3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let mut corners = Vec::with_capacity(4);
                for w in words {
                    let first = w.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        format!("line {line}: face corner {w:?} does not start with a vertex index")
                    })?;
                    // 1-based, or negative counting back from the last vertex so far.
                    let count = vertices.len() as i64;
                    let index = if i > 0 { i - 1 } else { count + i };
                    if i == 0 || !(0..count).contains(&index) {
                        return Err(format!(
                            "line {line}: face corner {i} names no vertex ({count} so far)"
                        ));
                    }
                    corners.push(index as u32);
                }
                if corners.len() < 3 {
                    return Err(format!(
                        "line {line}: a face needs at least 3 corners, got {}",
                        corners.len()
                    ));
                }
                for k in 1..corners.len() - 1 {
                    if triangles.len() == MAX_ELEMENTS {
                        return Err(format!("line {line}: more than {MAX_ELEMENTS} triangles"));
                    }
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                    triangle_materials.push(current);
                }
            }
            Some("usemtl") => {
                let name = words.collect::<Vec<_>>().join(" ");
                if name.is_empty() {
                    return Err(format!("line {line}: `usemtl` needs a material name"));
                }
                let k = match materials.iter().position(|m| *m == name) {
                    Some(k) => k,
                    None => {
                        materials.push(name);
                        materials.len() - 1
                    }
                };
                current = Some(k as u32);
            }
            _ => {}
        }
    }
    if triangles.is_empty() {
        return Err("no faces (`f` lines)".into());
    }
    Ok(ObjMesh {
        vertices,
        triangles,
        materials,
        triangle_materials,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertices_and_faces_are_read_and_quads_split_into_a_fan() {
        let m = parse_obj(
            "# a quad and a triangle\no ground\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0\n\
             vt 0 0\nvn 0 0 1\nusemtl road\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -3//1 -1//1 # again\n",
        )
        .unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.vertices[2], Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 3]]);
        assert_eq!(m.materials, vec!["road".to_string()]);
        assert_eq!(m.triangle_materials, vec![Some(0), Some(0), Some(0)]);
    }

    #[test]
    fn materials_are_named_per_face_in_first_use_order() {
        let m = parse_obj(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl Ice Sheet\nf 1 2 3\nusemtl road\nf 1 2 3\nusemtl Ice Sheet\nf 1 2 3\n",
        )
        .unwrap();
        assert_eq!(
            m.materials,
            vec!["Ice Sheet".to_string(), "road".to_string()]
        );
        assert_eq!(m.triangle_materials, vec![None, Some(0), Some(1), Some(0)]);
        assert!(parse_obj("v 0 0 0\nusemtl\n")
            .unwrap_err()
            .contains("line 2"));
    }

    #[test]
    fn a_bad_line_is_named() {
        let err = |t: &str| parse_obj(t).unwrap_err();
        assert!(err("v 0 0\nf 1 1 1\n").contains("line 1: a vertex needs x, y and z"));
        assert!(err("v 0 0 nan\n").contains("line 1: coordinate 3"));
        assert!(
            err("v 0 0 0\nv 1 0 0\nf 1 2 3\n").contains("line 3: face corner 3 names no vertex")
        );
        assert!(err("v 0 0 0\nf 1 1\n").contains("at least 3 corners"));
        assert!(err("v 0 0 0\nf a 1 1\n").contains("does not start with a vertex index"));
        assert!(err("v 0 0 0\n").contains("no faces"));
    }
}
