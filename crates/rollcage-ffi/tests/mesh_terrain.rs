//! Worlds on a triangle mesh (`rc_world_create_mesh`): a car parked on a bridge deck
//! rests on it, the mesh reads back as it went in, a surface map puts patches on it
//! (`rc_world_set_surface_map`), bad mesh data is refused with its
//! code and a message naming what is wrong, and random meshes (300 cases from a fixed
//! seed; `make fuzz` runs ROLLCAGE_FUZZ_CASES / 50) are refused that way or driven on
//! with a finite state, never a crash.

use rollcage::terrain::{append_box, Surface};
use rollcage::Vec3;
use rollcage_ffi::*;

mod common;
use common::*;

/// Flat ground 120 m square at z = 0, and a closed deck 0.3 m thick with its top at 3 m
/// over x in [-10, 10], y in [-3, 3]: flat vertices (x, y, z) and indices.
fn bridge() -> (Vec<f64>, Vec<u32>) {
    let mut v = vec![
        Vec3::new(-60.0, -60.0, 0.0),
        Vec3::new(60.0, -60.0, 0.0),
        Vec3::new(60.0, 60.0, 0.0),
        Vec3::new(-60.0, 60.0, 0.0),
    ];
    let mut t = vec![[0, 1, 2], [0, 2, 3]];
    append_box(
        &mut v,
        &mut t,
        Vec3::new(-10.0, -3.0, 2.7),
        Vec3::new(10.0, 3.0, 3.0),
    );
    (
        v.iter().flat_map(|p| p.to_array()).collect(),
        t.into_iter().flatten().collect(),
    )
}

fn create_mesh(v: &[f64], t: &[u32], thickness: f64) -> (RcStatus, RcWorld) {
    create_mesh_with(v, t, thickness, None)
}

/// A mesh world with, when given, a standard-palette index per triangle.
fn create_mesh_with(
    v: &[f64],
    t: &[u32],
    thickness: f64,
    surfaces: Option<&[u8]>,
) -> (RcStatus, RcWorld) {
    let mut w = 0;
    // SAFETY: the slices are live and sized as passed; null surfaces, palette and
    // primitives are allowed.
    let s = unsafe {
        rc_world_create_mesh(
            v.as_ptr(),
            v.len(),
            t.as_ptr(),
            t.len(),
            thickness,
            surfaces.map_or(std::ptr::null(), <[u8]>::as_ptr),
            std::ptr::null(),
            0,
            0,
            std::ptr::null(),
            0,
            0,
            &mut w,
        )
    };
    (s, w)
}

fn state(world: RcWorld, i: u32) -> RcVehicleState {
    let mut s = RcVehicleState::default();
    // SAFETY: valid struct and size.
    ok(
        unsafe { rc_vehicle_get_state(world, i, &mut s, std::mem::size_of::<RcVehicleState>()) },
        "state",
    );
    s
}

#[test]
fn a_car_placed_on_a_mesh_bridge_rests_on_its_deck_and_the_mesh_reads_back() {
    let _g = serial();
    let (v, t) = bridge();
    let (s, world) = create_mesh(&v, &t, RC_DEFAULT_MESH_THICKNESS);
    ok(s, "create mesh");
    let flat = create("flat");
    for w in [world, flat] {
        ok(rc_world_set_vehicle_count(w, 1), "count");
        ok(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "place");
        ok(rc_world_step(w, 1.0 / 240.0, 240 * 5), "settle 5 s");
    }
    let (on_deck, on_flat) = (state(world, 0), state(flat, 0));
    // The deck's top is 3 m up; the same springs sag the same (1 mm for the settle).
    let rise = on_deck.position[2] - on_flat.position[2];
    assert!(
        (rise - 3.0).abs() < 1e-3,
        "rests {rise} m above the flat car"
    );
    let mut grid = RcTerrainGrid::default();
    let (mut nv, mut nt) = (0, 0);
    // SAFETY: valid out pointers and sizes.
    unsafe {
        ok(
            rc_world_terrain_grid(world, &mut grid, std::mem::size_of::<RcTerrainGrid>()),
            "grid",
        );
        ok(
            rc_world_terrain_mesh_size(world, &mut nv, &mut nt),
            "mesh size",
        );
    }
    assert_eq!(grid.kind, RC_GROUND_MESH);
    assert_eq!((3 * nv as usize, 3 * nt as usize), (v.len(), t.len()));
    let (mut v2, mut t2) = (vec![0.0; v.len()], vec![0u32; t.len()]);
    // SAFETY: buffers of the sizes passed.
    ok(
        unsafe {
            rc_world_terrain_mesh(world, v2.as_mut_ptr(), v2.len(), t2.as_mut_ptr(), t2.len())
        },
        "mesh",
    );
    assert_eq!((v2, t2), (v, t));
    // A world on a heightfield has no mesh to give.
    // SAFETY: valid out pointers.
    expect(
        unsafe { rc_world_terrain_mesh_size(flat, &mut nv, &mut nt) },
        RcStatus::InvalidArgument,
        "mesh size of a plane",
    );
    for w in [world, flat] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn bad_mesh_data_is_refused_with_a_message_naming_it() {
    let _g = serial();
    let (v, t) = bridge();
    let cases: Vec<(Vec<f64>, Vec<u32>, f64, &str)> = vec![
        (v[..v.len() - 1].to_vec(), t.clone(), 1.0, "multiple of 3"),
        (v.clone(), t[..t.len() - 2].to_vec(), 1.0, "multiple of 3"),
        (v.clone(), vec![0, 1, 99], 1.0, "vertex 99"),
        (
            {
                let mut b = v.clone();
                b[7] = f64::NAN;
                b
            },
            t.clone(),
            1.0,
            "vertex 2",
        ),
        (v.clone(), vec![0, 0, 1], 1.0, "no triangle"),
        (v.clone(), t.clone(), 0.0, "thickness"),
        (v.clone(), t.clone(), f64::INFINITY, "thickness"),
    ];
    for (v, t, thickness, says) in cases {
        let (s, _) = create_mesh(&v, &t, thickness);
        expect(s, RcStatus::InvalidArgument, says);
        assert!(
            message().contains(says),
            "`{}` should name {says}",
            message()
        );
    }
    let mut w = 0;
    // SAFETY: deliberately null data with a non-zero length: refused, not read.
    let s = unsafe {
        rc_world_create_mesh(
            std::ptr::null(),
            9,
            t.as_ptr(),
            3,
            1.0,
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
            std::ptr::null(),
            0,
            0,
            &mut w,
        )
    };
    expect(s, RcStatus::NullPointer, "null vertices");
}

#[test]
fn random_meshes_are_refused_or_driven_on_never_crashed() {
    let _g = serial();
    let mut rng = Rng(0x51f3_9a0c_77d2_e845, false);
    let cases = fuzz_cases();
    let (mut made, mut refused) = (0, 0);
    for case in 0..cases {
        // Half the cases hostile throughout (NaN, infinite, huge values, bad indices),
        // half with only their shape random: a bumpy floor under the origin and a soup
        // of triangles over it, some standing, some upside down.
        rng.1 = rng.below(2) == 0;
        let mut v = Vec::new();
        let side = 1 + rng.below(5) as usize;
        for j in 0..=side {
            for i in 0..=side {
                let at = |k: usize| -20.0 + 40.0 * k as f64 / side as f64;
                v.extend([at(i), at(j), rng.value(0.5)]);
            }
        }
        let floor = v.len() / 3;
        let mut t = Vec::new();
        for j in 0..side {
            for i in 0..side {
                let a = (j * (side + 1) + i) as u32;
                let (b, c, d) = (a + 1, a + side as u32 + 2, a + side as u32 + 1);
                t.extend([a, b, c, a, c, d]);
            }
        }
        for _ in 0..rng.below(30) {
            v.extend([rng.value(15.0), rng.value(15.0), rng.value(3.0)]);
        }
        let count = v.len() / 3;
        for _ in 0..rng.below(20) {
            for _ in 0..3 {
                // Hostile cases sometimes name a vertex past the end.
                let bound = if rng.1 { count + 2 } else { count } as u64;
                t.push(rng.below(bound.max(1)) as u32);
            }
        }
        if rng.1 && rng.below(4) == 0 {
            v.pop(); // a length that is not a multiple of 3
        }
        let thickness = [1.0, 0.3, rng.value(2.0), 1e-9, 5.0][rng.below(5) as usize];
        let (s, w) = create_mesh(&v, &t, thickness);
        match s {
            RcStatus::Ok => {
                made += 1;
                let what = format!("case {case} ({floor} floor vertices)");
                drive_on_and_destroy(w, 0.5, -0.5, 0.4, &what);
            }
            RcStatus::InvalidArgument => {
                refused += 1;
                assert!(
                    !message().is_empty(),
                    "case {case}: a refusal without a message"
                );
            }
            other => panic!("case {case}: {other:?}: {}", message()),
        }
    }
    eprintln!("random meshes: {made} made and driven on, {refused} refused");
    // Both outcomes must occur, or the generator tests only one path.
    assert!(
        made > cases / 20 && refused > cases / 20,
        "made {made}, refused {refused}"
    );
}

#[test]
fn triangles_carry_their_own_surfaces_through_the_abi() {
    let _g = serial();
    // A road along x: asphalt for x < 0, ice beyond (standard palette 0 and 5).
    let v = [
        -200.0, -20.0, 0.0, 0.0, -20.0, 0.0, 0.0, 20.0, 0.0, -200.0, 20.0, 0.0, 200.0, -20.0, 0.0,
        200.0, 20.0, 0.0,
    ];
    let t = [0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2];
    let surfaces = [0u8, 0, 5, 5];
    let create = |surfaces: &[u8]| create_mesh_with(&v, &t, 1.0, Some(surfaces));
    let (s, world) = create(&surfaces);
    ok(s, "create");
    let mut back = [9u8; 4];
    // SAFETY: a buffer of the size passed.
    ok(
        unsafe { rc_world_terrain_mesh_surfaces(world, back.as_mut_ptr(), back.len()) },
        "surfaces",
    );
    assert_eq!(back, surfaces);
    ok(rc_world_set_vehicle_count(world, 2), "count");
    ok(rc_vehicle_place(world, 0, -50.0, 0.0, 0.0, 0.0), "place");
    ok(rc_vehicle_place(world, 1, 50.0, 0.0, 0.0, 0.0), "place");
    ok(rc_world_step(world, 1.0 / 240.0, 60), "step");
    // Asphalt's Kf 0.9 under car 0, ice's 0.1 under car 1 (exact: the palette's values).
    for (i, kf) in [(0, 0.9), (1, 0.1)] {
        let st = state(world, i);
        assert!(
            st.wheels.iter().all(|w| w.surface_friction == kf),
            "car {i}: {:?}",
            st.wheels.map(|w| w.surface_friction)
        );
    }
    ok(rc_world_destroy(world), "destroy");
    // An index past the standard palette's six is refused, naming the triangle.
    let (s, _) = create(&[0, 0, 6, 0]);
    expect(s, RcStatus::InvalidArgument, "index 6");
    assert!(message().contains("triangle 2"), "{}", message());
}

#[test]
fn a_car_placed_below_a_height_rests_under_the_deck() {
    let _g = serial();
    let (v, t) = bridge();
    let (s, world) = create_mesh(&v, &t, RC_DEFAULT_MESH_THICKNESS);
    ok(s, "create");
    ok(rc_world_set_vehicle_count(world, 2), "count");
    // The deck's top is 3 m up, its underside 2.7 m: car 0 on it, car 1 under it.
    ok(rc_vehicle_place(world, 0, 0.0, 0.0, 0.0, 0.0), "place");
    ok(
        rc_vehicle_place_below(world, 1, 0.0, 0.0, 2.5, 0.0, 0.0),
        "place below",
    );
    ok(rc_world_step(world, 1.0 / 240.0, 240 * 3), "settle");
    let (top, road) = (state(world, 0), state(world, 1));
    // The same springs: 3 m apart once settled (1 mm for the settle).
    assert!(((top.position[2] - road.position[2]) - 3.0).abs() < 1e-3);
    expect(
        rc_vehicle_place_below(world, 1, 0.0, 0.0, f64::NAN, 0.0, 0.0),
        RcStatus::InvalidArgument,
        "NaN z",
    );
    assert!(message().contains("z"), "{}", message());
    expect(
        rc_vehicle_place_below(world, 7, 0.0, 0.0, 1.0, 0.0, 0.0),
        RcStatus::IndexOutOfRange,
        "index",
    );
    ok(rc_world_destroy(world), "destroy");
}

/// `rc_world_set_surface_map` on `world`: cells `cells` (x fastest) over an `nx` x `ny`
/// grid of `cell` m from `origin`, the standard palette, `outside` off the grid.
fn set_surface_map(
    world: RcWorld,
    origin: [f64; 2],
    cell: f64,
    (nx, ny): (u32, u32),
    cells: &[u8],
    outside: u32,
) -> RcStatus {
    let map = RcSurfaceMap {
        origin,
        cell_size: cell,
        nx,
        ny,
        outside,
    };
    // SAFETY: a live struct of its size and a slice of the length passed; null palette.
    unsafe {
        rc_world_set_surface_map(
            world,
            &map,
            std::mem::size_of::<RcSurfaceMap>(),
            cells.as_ptr(),
            cells.len(),
            std::ptr::null(),
            0,
            0,
        )
    }
}

#[test]
fn a_surface_map_puts_an_ice_patch_on_a_mesh_and_is_refused_once_cars_are_on_it() {
    let _g = serial();
    let (v, t) = bridge();
    let (s, world) = create_mesh(&v, &t, RC_DEFAULT_MESH_THICKNESS);
    ok(s, "create mesh");
    ok(rc_world_set_threads(world, 2), "threads");
    // Two 20 m cells from x = 20: the western one ice (standard index 5), the eastern
    // asphalt; everywhere else gravel (index 2).
    ok(
        set_surface_map(world, [20.0, -10.0], 20.0, (2, 1), &[5, 0], 2),
        "surface map",
    );
    let mut threads = 0;
    // SAFETY: a valid out pointer.
    ok(unsafe { rc_world_threads(world, &mut threads) }, "threads");
    assert_eq!(threads, 2, "the world's settings are kept");
    ok(rc_world_set_vehicle_count(world, 3), "count");
    for (i, x) in [30.0, 50.0, -30.0].into_iter().enumerate() {
        ok(rc_vehicle_place(world, i as u32, x, 0.0, 0.0, 0.0), "place");
    }
    ok(rc_world_step(world, 1.0 / 240.0, 240), "settle");
    for (i, want) in [
        (0, Surface::ICE),
        (1, Surface::ASPHALT),
        (2, Surface::GRAVEL),
    ] {
        let s = state(world, i);
        for w in &s.wheels {
            assert!(w.in_contact == 1.0, "car {i} stands on the mesh");
            assert_eq!(
                w.surface_friction, want.friction,
                "car {i} on {}",
                want.name
            );
        }
    }
    // For drawing, each triangle reads the map's surface under its centroid: here all
    // of them lie off the two cells, on the gravel outside.
    let mut tris = vec![9u8; t.len() / 3];
    // SAFETY: a buffer of the length passed.
    ok(
        unsafe { rc_world_terrain_mesh_surfaces(world, tris.as_mut_ptr(), tris.len()) },
        "mesh surfaces",
    );
    assert!(tris.iter().all(|&k| k == 2), "{tris:?}");
    // With cars on it the map can no longer change, and a bad map changes nothing.
    expect(
        set_surface_map(world, [0.0, 0.0], 1.0, (1, 1), &[0], 0),
        RcStatus::InvalidArgument,
        "a map under cars",
    );
    let (s, fresh) = create_mesh(&v, &t, RC_DEFAULT_MESH_THICKNESS);
    ok(s, "create mesh");
    for (origin, cell, size, cells, outside, what) in [
        (
            [0.0, 0.0],
            1.0,
            (2, 2),
            vec![0u8; 3],
            0,
            "3 cells for 2 x 2",
        ),
        (
            [0.0, 0.0],
            1.0,
            (1, 1),
            vec![6],
            0,
            "index 6 past the palette",
        ),
        (
            [0.0, 0.0],
            1.0,
            (1, 1),
            vec![0],
            6,
            "outside past the palette",
        ),
        (
            [0.0, 0.0],
            1.0,
            (1, 1),
            vec![0],
            300,
            "outside beyond a byte",
        ),
        ([0.0, 0.0], 0.0, (1, 1), vec![0], 0, "a zero cell"),
        ([f64::NAN, 0.0], 1.0, (1, 1), vec![0], 0, "a NaN origin"),
    ] {
        expect(
            set_surface_map(fresh, origin, cell, size, &cells, outside),
            RcStatus::InvalidArgument,
            what,
        );
    }
    ok(rc_world_set_vehicle_count(fresh, 1), "count");
    ok(rc_vehicle_place(fresh, 0, 30.0, 0.0, 0.0, 0.0), "place");
    ok(rc_world_step(fresh, 1.0 / 240.0, 60), "step");
    let still = state(fresh, 0).wheels[0].surface_friction;
    assert_eq!(still, Surface::ASPHALT.friction, "still the one surface");
    // A mesh whose triangles carry their own surfaces keeps them: refused.
    let own = vec![1u8; t.len() / 3];
    let (s, painted) = create_mesh_with(&v, &t, RC_DEFAULT_MESH_THICKNESS, Some(&own));
    ok(s, "create painted mesh");
    expect(
        set_surface_map(painted, [0.0, 0.0], 1.0, (1, 1), &[5], 0),
        RcStatus::InvalidArgument,
        "a map over a mesh's own surfaces",
    );
    ok(rc_world_destroy(painted), "destroy");
    // SAFETY: a live struct of the wrong size.
    let wrong = unsafe {
        rc_world_set_surface_map(
            world,
            &RcSurfaceMap::default(),
            4,
            [0u8].as_ptr(),
            1,
            std::ptr::null(),
            0,
            0,
        )
    };
    expect(wrong, RcStatus::WrongSize, "a struct of 4 bytes");
    for w in [world, fresh] {
        ok(rc_world_destroy(w), "destroy");
    }
}
