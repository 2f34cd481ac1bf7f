//! Heightmap import: each format round-trips a known ramp of heights, with its cell
//! size, origin and row order.

use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rollcage-hm-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Loads a one-vehicle scenario over heightfield `spec` and returns the terrain height
/// at world points.
fn heights_at(spec: &str, points: &[(f64, f64)]) -> Vec<f64> {
    let text = format!(
        "name = \"hm\"\nduration = 0.1\n[terrain.ground.heightfield]\n{spec}\n[[vehicles]]\n[vehicles.driver.coast_down]\n"
    );
    let p = rollcage_scenario::load_str(&text, "hm.toml", Some(&std::env::temp_dir()))
        .unwrap_or_else(|e| panic!("{e}"));
    points
        .iter()
        .map(|&(x, y)| p.terrain.height_at(x, y).unwrap())
        .collect()
}

// A 3 x 2 raster (3 columns, 2 rows) with values 0..5 in file order; first row north.
// With cell 10 m and origin (100, 200): the first row lies at y = 210, the second at 200.

#[test]
fn a_16_bit_png_maps_white_to_height_scale_with_the_first_row_north() {
    let path = tmp("h.png");
    let f = std::fs::File::create(&path).unwrap();
    let mut enc = png::Encoder::new(f, 3, 2);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let mut w = enc.write_header().unwrap();
    let vals: [u16; 6] = [0, 13107, 26214, 39321, 52428, 65535]; // 0..1 in fifths
    let bytes: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
    w.write_image_data(&bytes).unwrap();
    drop(w);
    let spec = format!(
        "file = {:?}\ncell_size = 10.0\norigin = [100.0, 200.0]\nheight_scale = 50.0\nheight_offset = 1.0",
        path.to_str().unwrap()
    );
    // (x, y) -> file value index: north row (y=210) holds 0,1,2; south row (y=200) 3,4,5.
    let h = heights_at(
        &spec,
        &[
            (100.0, 210.0),
            (120.0, 210.0),
            (100.0, 200.0),
            (120.0, 200.0),
        ],
    );
    let want = [1.0, 1.0 + 50.0 * 0.4, 1.0 + 50.0 * 0.6, 1.0 + 50.0];
    for (g, w) in h.iter().zip(want) {
        assert!((g - w).abs() < 1e-6, "{h:?} vs {want:?}");
    }
}

fn npy_bytes(descr: &str, shape: &str, data: &[u8], fortran: bool) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

#[test]
fn npy_reads_floats_and_ints_in_either_byte_and_memory_order() {
    let vals = [0.0f64, 1.0, 2.0, 3.0, 4.0, 5.0];
    let c_f4: Vec<u8> = vals
        .iter()
        .flat_map(|v| (*v as f32).to_le_bytes())
        .collect();
    let c_be_i2: Vec<u8> = vals
        .iter()
        .flat_map(|v| (*v as i16).to_be_bytes())
        .collect();
    // Fortran order stores columns: (0, 3), (1, 4), (2, 5).
    let f_f8: Vec<u8> = [0.0f64, 3.0, 1.0, 4.0, 2.0, 5.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    for (k, bytes) in [
        npy_bytes("<f4", "(2, 3)", &c_f4, false),
        npy_bytes(">i2", "(2, 3)", &c_be_i2, false),
        npy_bytes("<f8", "(2, 3)", &f_f8, true),
    ]
    .into_iter()
    .enumerate()
    {
        let r = rollcage_scenario::heightmap::parse_npy(&bytes).unwrap();
        assert_eq!((r.width, r.height), (3, 2), "case {k}");
        assert_eq!(r.values, vals, "case {k}");
    }
    let path = tmp("h.npy");
    std::fs::write(&path, npy_bytes("<f4", "(2, 3)", &c_f4, false)).unwrap();
    let spec = format!(
        "file = {:?}\ncell_size = 10.0\norigin = [100.0, 200.0]\nheight_scale = 2.0",
        path.to_str().unwrap()
    );
    let h = heights_at(&spec, &[(110.0, 210.0), (110.0, 200.0)]);
    assert_eq!(h, [2.0, 8.0]);
}

#[test]
fn truncated_or_odd_npy_files_are_errors_not_panics() {
    for bytes in [
        b"\x93NUMPY".to_vec(),
        npy_bytes("<f4", "(2, 3)", &[0u8; 5], false),
        npy_bytes("<c16", "(2, 3)", &[0u8; 96], false),
        npy_bytes("<f4", "(6,)", &[0u8; 24], false),
        npy_bytes("<f4", "(2, 99999999999)", &[0u8; 24], false),
        npy_bytes("", "(2, 3)", &[0u8; 24], false),
    ] {
        assert!(rollcage_scenario::heightmap::parse_npy(&bytes).is_err());
    }
}

#[test]
fn npy_item_sizes_that_overflow_or_are_not_read_are_refused_with_a_message_not_a_panic() {
    // `n * size` wrapped to 0 for this one and then indexed past the data (review repro).
    for descr in [
        "<f4611686018427387904",
        "<f18446744073709551615",
        "<i3",
        "<f16",
        "<u0",
        "|b2",
    ] {
        let bytes = npy_bytes(descr, "(2, 2)", &[0u8; 64], false);
        let err = rollcage_scenario::heightmap::parse_npy(&bytes)
            .expect_err(descr)
            .to_string();
        assert!(err.contains("is not supported"), "{descr}: {err}");
        assert!(err.contains(descr), "{descr}: {err}");
    }
}

#[test]
fn a_geotiff_takes_its_cell_size_and_origin_from_its_tags() {
    use tiff::encoder::{colortype, TiffEncoder};
    use tiff::tags::Tag;
    let path = tmp("h.tif");
    let f = std::fs::File::create(&path).unwrap();
    let mut enc = TiffEncoder::new(f).unwrap();
    let mut img = enc.new_image::<colortype::Gray32Float>(3, 2).unwrap();
    img.encoder()
        .write_tag(Tag::ModelPixelScaleTag, &[10.0f64, 10.0, 0.0][..])
        .unwrap();
    // Pixel (0, 0)'s top-left corner sits at map (95, 215): its centre is (100, 210).
    img.encoder()
        .write_tag(
            Tag::ModelTiepointTag,
            &[0.0f64, 0.0, 0.0, 95.0, 215.0, 0.0][..],
        )
        .unwrap();
    img.write_data(&[0.0f32, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    let spec = format!("file = {:?}", path.to_str().unwrap());
    let h = heights_at(
        &spec,
        &[
            (100.0, 210.0),
            (120.0, 210.0),
            (100.0, 200.0),
            (120.0, 200.0),
        ],
    );
    assert_eq!(h, [0.0, 2.0, 3.0, 5.0]);
}

#[test]
fn the_committed_jacksboro_dem_loads_with_its_documented_range() {
    let p = rollcage_scenario::load_file(
        &PathBuf::from(rollcage_scenario::builtin::SCENARIO_DIR).join("jacksboro_drive.toml"),
    )
    .unwrap();
    let rollcage::Ground::Heightfield(hf) = p.terrain.ground() else {
        panic!("a heightfield");
    };
    // scripts/import_jacksboro.py reports 374 x 398 samples at 80 m, 245..1074 m.
    assert_eq!((hf.nx(), hf.ny(), hf.cell_size()), (374, 398, 80.0));
    assert!((hf.min_height() - 245.0).abs() < 1.0 && (hf.max_height() - 1074.0).abs() < 1.0);
}

#[test]
fn procedural_terrain_is_the_same_for_the_same_seed_and_differs_for_another() {
    let load = |seed: u64| {
        let text = format!(
            "name = \"p\"\nduration = 0.1\n[terrain.ground.procedural]\nseed = {seed}\nsamples = [65, 65]\ncell_size = 2.0\namplitude = 3.0\nwavelength = 40.0\n[[vehicles]]\n[vehicles.driver.coast_down]\n"
        );
        let p = rollcage_scenario::load_str(&text, "p.toml", None).unwrap();
        let rollcage::Ground::Heightfield(hf) = p.terrain.ground() else {
            panic!()
        };
        hf.heights().to_vec()
    };
    let a = load(7);
    assert_eq!(a, load(7));
    assert_ne!(a, load(8));
    // Heights stay within +-amplitude and use a fair part of it.
    let max = a.iter().fold(0.0f64, |m, h| m.max(h.abs()));
    assert!(max <= 3.0 && max > 0.5, "max |h| = {max}");
}
