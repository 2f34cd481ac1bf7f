//! Heightmap import: 8/16-bit grayscale PNG, NumPy `.npy` and (Geo)TIFF rasters.
//!
//! Every reader returns a [`Raster`]: samples in file order (first row first, columns
//! left to right = west to east) plus whatever georeferencing the file carries. The
//! scenario loader turns it into a `rollcage::Heightfield` (rows flipped so that the
//! heightfield's row 0 is the southern edge, as the core wants).

use std::io::Read;
use std::path::Path;

/// The most samples a raster may have (4096 x 4096): bounds memory on hostile files.
pub const MAX_SAMPLES: usize = 4096 * 4096;

/// A raster read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    /// Columns (west to east).
    pub width: usize,
    /// Rows (in file order).
    pub height: usize,
    /// `width * height` raw values, row-major in file order, already normalised for PNG
    /// (`v / v_max`, in [0, 1]).
    pub values: Vec<f64>,
    /// GeoTIFF `ModelPixelScale` (x, y) in map units, if present.
    pub pixel_scale: Option<[f64; 2]>,
    /// GeoTIFF `ModelTiepoint`: raster (i, j) and the map (x, y) it sits at, if present.
    pub tiepoint: Option<([f64; 2], [f64; 2])>,
}

fn check_size(width: usize, height: usize) -> Result<(), String> {
    if width < 2 || height < 2 {
        return Err(format!(
            "raster is {width} x {height}; a heightfield needs at least 2 x 2 samples"
        ));
    }
    if width.saturating_mul(height) > MAX_SAMPLES {
        return Err(format!(
            "raster is {width} x {height}; at most {MAX_SAMPLES} samples are accepted"
        ));
    }
    Ok(())
}

/// Reads a grayscale PNG (8 or 16 bits), normalising values to [0, 1].
pub fn read_png(path: &Path) -> Result<Raster, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder.read_info().map_err(|e| format!("not a PNG: {e}"))?;
    let info = reader.info();
    let (width, height) = (info.width as usize, info.height as usize);
    check_size(width, height)?;
    if info.color_type != png::ColorType::Grayscale {
        return Err(format!(
            "PNG colour type is {:?}; a heightmap must be grayscale (8 or 16 bit)",
            info.color_type
        ));
    }
    let depth = info.bit_depth;
    let mut buf = vec![0u8; reader.output_buffer_size()];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("corrupt PNG: {e}"))?;
    let line = frame.line_size;
    let mut values = Vec::with_capacity(width * height);
    for r in 0..height {
        let row = &buf[r * line..(r + 1) * line];
        for c in 0..width {
            let v = match depth {
                png::BitDepth::Sixteen => {
                    u16::from_be_bytes([row[2 * c], row[2 * c + 1]]) as f64 / 65535.0
                }
                png::BitDepth::Eight => row[c] as f64 / 255.0,
                other => return Err(format!("PNG bit depth {other:?}; use 8 or 16")),
            };
            values.push(v);
        }
    }
    Ok(Raster {
        width,
        height,
        values,
        pixel_scale: None,
        tiepoint: None,
    })
}

/// Reads a 2-D `.npy` array of any integer or float type (either byte order, C or
/// Fortran order).
pub fn read_npy(path: &Path) -> Result<Raster, String> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(|e| format!("cannot open: {e}"))?
        .take((MAX_SAMPLES * 8 + 65_536) as u64)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    parse_npy(&bytes)
}

/// Parses the bytes of a `.npy` file (see [`read_npy`]).
pub fn parse_npy(bytes: &[u8]) -> Result<Raster, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not a .npy file (bad magic)".into());
    }
    let major = bytes[6];
    let (hlen, start) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => return Err(format!(".npy version {major} is not supported")),
    };
    let header = bytes
        .get(start..start.saturating_add(hlen))
        .ok_or(".npy header is truncated")?;
    let header = std::str::from_utf8(header).map_err(|_| ".npy header is not text")?;
    let field = |key: &str| -> Result<&str, String> {
        let k = format!("'{key}':");
        let at = header
            .find(&k)
            .ok_or_else(|| format!(".npy header has no '{key}'"))?;
        Ok(header[at + k.len()..].trim_start())
    };
    let descr = field("descr")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .ok_or(".npy 'descr' is not a string")?;
    let fortran = field("fortran_order")?.starts_with("True");
    let shape = field("shape")?;
    let shape = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or(".npy 'shape' is not a tuple")?;
    let dims: Vec<usize> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("bad .npy shape entry {s:?}"))
        })
        .collect::<Result<_, _>>()?;
    if dims.len() != 2 {
        return Err(format!(
            ".npy array has {} dimensions; a heightmap is 2-D (rows, columns)",
            dims.len()
        ));
    }
    let (height, width) = (dims[0], dims[1]);
    check_size(width, height)?;
    let (order, kind, size) = {
        let mut ch = descr.chars();
        let order = ch.next().ok_or("empty .npy descr")?;
        let kind = ch.next().ok_or("bad .npy descr")?;
        let size: usize = ch
            .as_str()
            .parse()
            .map_err(|_| format!("bad .npy descr {descr:?}"))?;
        (order, kind, size)
    };
    // Only the item sizes read below: anything else (a made-up `<f4611686018427387904`
    // included) is refused before the size is multiplied by anything.
    let supported = matches!(
        (kind, size),
        ('f', 4 | 8) | ('i' | 'u', 1 | 2 | 4 | 8) | ('b', 1)
    );
    if !supported {
        return Err(format!(
            ".npy dtype {descr:?} is not supported (float32/64 or an integer type)"
        ));
    }
    let big = order == '>';
    // check_size bounds width * height, and size is at most 8: neither product
    // overflows; checked anyway so that no header can make this panic.
    let n = width.checked_mul(height).ok_or(".npy shape is too large")?;
    let needed = n.checked_mul(size).ok_or(".npy shape is too large")?;
    let data = &bytes[start + hlen..];
    if data.len() < needed {
        return Err(format!(
            ".npy data is truncated: {} bytes for {n} samples of {size} bytes",
            data.len()
        ));
    }
    let mut values = Vec::with_capacity(n);
    for k in 0..n {
        let b = &data[k * size..(k + 1) * size];
        let mut a = [0u8; 8];
        a[..size.min(8)].copy_from_slice(&b[..size.min(8)]);
        if big {
            a[..size.min(8)].reverse();
        }
        let v = match (kind, size) {
            ('f', 4) => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            ('f', 8) => f64::from_le_bytes(a),
            ('i', 1) => a[0] as i8 as f64,
            ('u', 1) | ('b', 1) => a[0] as f64,
            ('i', 2) => i16::from_le_bytes([a[0], a[1]]) as f64,
            ('u', 2) => u16::from_le_bytes([a[0], a[1]]) as f64,
            ('i', 4) => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            ('u', 4) => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            ('i', 8) => i64::from_le_bytes(a) as f64,
            ('u', 8) => u64::from_le_bytes(a) as f64,
            _ => return Err(format!(".npy dtype {descr:?} is not supported")),
        };
        values.push(v);
    }
    if fortran {
        // Column-major on disk: transpose to row-major.
        let mut t = vec![0.0; n];
        for r in 0..height {
            for c in 0..width {
                t[r * width + c] = values[c * height + r];
            }
        }
        values = t;
    }
    Ok(Raster {
        width,
        height,
        values,
        pixel_scale: None,
        tiepoint: None,
    })
}

/// Reads the first band of a (Geo)TIFF of any integer or float sample type, with the
/// GeoTIFF pixel scale (tag 33550) and tie point (tag 33922) where present.
pub fn read_tiff(path: &Path) -> Result<Raster, String> {
    use tiff::decoder::{Decoder, DecodingResult};
    use tiff::tags::Tag;
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    let mut dec =
        Decoder::new(std::io::BufReader::new(file)).map_err(|e| format!("not a TIFF: {e}"))?;
    let (w, h) = dec.dimensions().map_err(|e| format!("corrupt TIFF: {e}"))?;
    let (width, height) = (w as usize, h as usize);
    check_size(width, height)?;
    let channels = match dec.colortype().map_err(|e| format!("corrupt TIFF: {e}"))? {
        tiff::ColorType::Gray(_) => 1,
        other => {
            return Err(format!(
                "TIFF colour type {other:?}; an elevation model has one gray band"
            ))
        }
    };
    let pixel_scale = dec
        .find_tag(Tag::ModelPixelScaleTag)
        .ok()
        .flatten()
        .and_then(|v| v.into_f64_vec().ok())
        .filter(|v| v.len() >= 2)
        .map(|v| [v[0], v[1]]);
    let tiepoint = dec
        .find_tag(Tag::ModelTiepointTag)
        .ok()
        .flatten()
        .and_then(|v| v.into_f64_vec().ok())
        .filter(|v| v.len() >= 6)
        .map(|v| ([v[0], v[1]], [v[3], v[4]]));
    let img = dec
        .read_image()
        .map_err(|e| format!("cannot decode TIFF: {e}"))?;
    let values: Vec<f64> = match img {
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U64(v) => v.into_iter().map(|x| x as f64).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I64(v) => v.into_iter().map(|x| x as f64).collect(),
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
    };
    if values.len() != width * height * channels {
        return Err(format!(
            "TIFF holds {} samples for {width} x {height}",
            values.len()
        ));
    }
    Ok(Raster {
        width,
        height,
        values,
        pixel_scale,
        tiepoint,
    })
}
