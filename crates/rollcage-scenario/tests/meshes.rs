//! Mesh import from Wavefront OBJ: the committed bridge lands in world axes with its
//! iced deck, a y-up file turns to z up, scale and offset apply, and a material mapped
//! to a surface that does not exist (or a mapping for a material the file lacks) is
//! refused with its field; `terrain_from_obj` reads a file as a scenario would.

use std::path::PathBuf;

use rollcage::Surface;
use rollcage_scenario::builtin;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollcage-mesh-tests-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 10 m square at height 1 in the file's axes, y up (the square lies in file x, z),
/// counter-clockwise seen from file +y; its two triangles named `Slick` and `road`.
const SQUARE_Y_UP: &str = "v 0 1 0\nv 10 1 0\nv 10 1 -10\nv 0 1 -10\n\
                           usemtl Slick\nf 1 2 3\nusemtl road\nf 1 3 4\n";

fn load(mesh_keys: &str) -> Result<rollcage_scenario::Prepared, String> {
    // The tests run in parallel: each load writes a folder of its own.
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let d = dir().join(
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            .to_string(),
    );
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("square.obj"), SQUARE_Y_UP).unwrap();
    let text = format!(
        "name = \"m\"\nduration = 0.1\n[terrain.ground.mesh]\nfile = \"square.obj\"\n{mesh_keys}\n[[vehicles]]\n[vehicles.driver.coast_down]\n"
    );
    rollcage_scenario::load_str(&text, "m.toml", Some(&d)).map_err(|e| e.to_string())
}

#[test]
fn the_committed_bridge_stands_in_world_axes_with_its_deck_iced() {
    let p = rollcage_scenario::load_file(&builtin::path("bridge").unwrap()).unwrap();
    let at = |x: f64, y: f64| p.terrain.sample(x, y).unwrap();
    // The deck's top is 4.2 m up in the world (file y); exact, as the file's numbers.
    let deck = at(55.0, 0.0);
    assert_eq!(deck.height, 4.2);
    assert_eq!(
        deck.friction,
        Surface::ICE.friction,
        "DeckIce is mapped to ice"
    );
    // The ramp (Concrete, not mapped) and the ground (no material) take the base
    // surface, asphalt; half way up the ramp it is 2.1 m high.
    let ramp = at(32.5, 0.0);
    assert!((ramp.height - 2.1).abs() < 1e-12, "ramp at {}", ramp.height);
    assert_eq!(ramp.friction, Surface::ASPHALT.friction);
    let ground = at(0.0, 50.0);
    assert_eq!(
        (ground.height, ground.friction),
        (0.0, Surface::ASPHALT.friction)
    );
}

#[test]
fn a_y_up_file_turns_to_z_up_and_is_scaled_then_offset() {
    let p =
        load("up = \"y\"\nscale = 2.0\noffset = [5.0, 0.0, 1.0]\nmaterials = { Slick = \"ice\" }")
            .unwrap();
    // File (x, y, z) -> world (x, -z, y), times 2, plus (5, 0, 1): the square covers
    // world x in [5, 25], y in [0, 20] at z = 2 * 1 + 1 = 3.
    let lower = p.terrain.sample(20.0, 2.0).unwrap(); // triangle 1 2 3: Slick
    let upper = p.terrain.sample(8.0, 18.0).unwrap(); // triangle 1 3 4: road
    assert_eq!((lower.height, upper.height), (3.0, 3.0));
    assert_eq!(
        lower.normal,
        rollcage::Vec3::Z,
        "still facing up: windings kept"
    );
    assert_eq!(lower.friction, Surface::ICE.friction);
    // `road` is not mapped and not a surface's name: the base surface, asphalt.
    assert_eq!(upper.friction, Surface::ASPHALT.friction);
    assert!(
        p.terrain.sample(30.0, 10.0).is_none(),
        "nothing off the square"
    );
}

#[test]
fn a_bad_material_mapping_is_refused_with_its_field() {
    let e = load("up = \"y\"\nmaterials = { Slick = \"butter\" }").unwrap_err();
    assert!(
        e.contains("terrain.ground.mesh.materials.Slick")
            && e.contains("unknown surface \"butter\""),
        "{e}"
    );
    let e = load("up = \"y\"\nmaterials = { Tarmac = \"ice\" }").unwrap_err();
    assert!(
        e.contains("\"Tarmac\" is not a material of square.obj (it has: Slick, road)"),
        "{e}"
    );
    let e = load("up = \"y\"\nscale = 0.0").unwrap_err();
    assert!(e.contains("terrain.ground.mesh.scale"), "{e}");
}

#[test]
fn an_obj_file_without_a_scenario_gives_the_same_terrain_and_names_its_fields() {
    // The scenario's terrain and `terrain_from_obj` on the same file and keys sample
    // alike: height, normal and the mapped ice (Kf 0.1) on the Slick triangle.
    let keys = "up = \"y\"\nscale = 2.0\nmaterials = { Slick = \"ice\" }";
    let scenario = load(keys).unwrap().terrain;
    let d = dir().join("direct");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("square.obj"), SQUARE_Y_UP).unwrap();
    let mut spec = rollcage_scenario::spec::MeshSpec {
        file: "square.obj".into(),
        up: rollcage_scenario::spec::UpAxis::Y,
        scale: 2.0,
        offset: [0.0; 3],
        thickness: 1.0,
        materials: [("Slick".to_string(), "ice".to_string())].into(),
    };
    let direct = rollcage_scenario::terrain_from_obj(&spec, &d, Surface::ASPHALT).unwrap();
    for (x, y) in [(15.0, 2.0), (2.0, 15.0), (10.0, 10.0)] {
        assert_eq!(direct.sample(x, y), scenario.sample(x, y), "at ({x}, {y})");
    }
    assert_eq!(
        direct.sample(15.0, 2.0).unwrap().friction,
        Surface::ICE.friction
    );
    // Errors name the field as MeshSpec does, without the scenario's table path.
    spec.scale = 0.0;
    let e = rollcage_scenario::terrain_from_obj(&spec, &d, Surface::ASPHALT).unwrap_err();
    assert!(e.starts_with("scale: "), "{e}");
    spec.scale = 1.0;
    spec.materials = [("Nope".to_string(), "ice".to_string())].into();
    let e = rollcage_scenario::terrain_from_obj(&spec, &d, Surface::ASPHALT).unwrap_err();
    assert!(e.starts_with("materials.Nope: "), "{e}");
}
