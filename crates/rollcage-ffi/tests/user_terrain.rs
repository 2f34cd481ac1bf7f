//! Worlds on the caller's own terrain (`rc_world_create_heightfield`): a terrain read
//! back from a built-in scene drives the same bits as the scene itself, a flat
//! heightfield holds a parked car where flat ground does, bad terrain data is refused
//! with its code and a message naming what is wrong, and random terrain data (300 cases
//! from a fixed seed; `make fuzz` runs ROLLCAGE_FUZZ_CASES / 50) is either refused that
//! way or driven on with a finite state, never a crash.

use rollcage_ffi::*;

mod common;
use common::*;

/// Everything `rc_world_create_heightfield` takes, read back from `world`.
struct Exported {
    grid: RcTerrainGrid,
    heights: Vec<f64>,
    surfaces: Vec<u8>,
    /// Empty: the standard palette.
    palette: Vec<RcSurface>,
    primitives: Vec<RcPrimitive>,
}

fn export(world: RcWorld) -> Exported {
    let mut grid = RcTerrainGrid::default();
    let size = std::mem::size_of::<RcTerrainGrid>();
    // SAFETY: every out pointer addresses a buffer of the stated size.
    unsafe {
        ok(rc_world_terrain_grid(world, &mut grid, size), "grid");
        let n = (grid.nx * grid.ny) as usize;
        let mut heights = vec![0.0; n];
        ok(
            rc_world_terrain_heights(world, heights.as_mut_ptr(), n),
            "heights",
        );
        let mut surfaces = vec![0u8; n];
        ok(
            rc_world_terrain_surfaces(world, surfaces.as_mut_ptr(), n),
            "surfaces",
        );
        let mut count = 0;
        ok(
            rc_world_primitive_count(world, &mut count),
            "primitive count",
        );
        let primitives = (0..count)
            .map(|k| {
                let mut p = RcPrimitive::default();
                let s = std::mem::size_of::<RcPrimitive>();
                ok(rc_world_primitive(world, k, &mut p, s), "primitive");
                p
            })
            .collect();
        let palette = (0..grid.surface_count)
            .map(|k| {
                let mut p = RcSurface {
                    friction: 0.0,
                    name: [0; 32],
                };
                let s = std::mem::size_of::<RcSurface>();
                ok(rc_world_surface(world, k, &mut p, s), "surface");
                p
            })
            .collect();
        Exported {
            grid,
            heights,
            surfaces,
            palette,
            primitives,
        }
    }
}

/// Creates a world from `e`, with `surfaces` when `with_surfaces`.
fn import(e: &Exported, with_surfaces: bool) -> (RcStatus, RcWorld) {
    let mut w = 0;
    // SAFETY: the slices are live and sized as passed.
    let s = unsafe {
        rc_world_create_heightfield(
            &e.grid,
            std::mem::size_of::<RcTerrainGrid>(),
            e.heights.as_ptr(),
            e.heights.len(),
            if with_surfaces {
                e.surfaces.as_ptr()
            } else {
                std::ptr::null()
            },
            if e.palette.is_empty() {
                std::ptr::null()
            } else {
                e.palette.as_ptr()
            },
            e.palette.len(),
            std::mem::size_of::<RcSurface>(),
            if e.primitives.is_empty() {
                std::ptr::null()
            } else {
                e.primitives.as_ptr()
            },
            e.primitives.len(),
            std::mem::size_of::<RcPrimitive>(),
            &mut w,
        )
    };
    (s, w)
}

/// Drives one car for 6 s from (x, y) with throttle and a weave; returns the state hash.
fn drive(world: RcWorld, x: f64, y: f64) -> u64 {
    ok(rc_world_set_vehicle_count(world, 1), "count");
    ok(rc_vehicle_place(world, 0, x, y, 0.3, 0.0), "place");
    for frame in 0..360 {
        let c = RcControls {
            throttle: 0.7,
            steer: (frame as f64 * 0.02).sin() * 0.4,
            ..Default::default()
        };
        // SAFETY: valid struct and size.
        ok(
            unsafe { rc_vehicle_set_controls(world, 0, &c, std::mem::size_of::<RcControls>()) },
            "controls",
        );
        ok(rc_world_step(world, 1.0 / 240.0, 4), "step");
    }
    let mut h = 0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_state_hash(world, &mut h) }, "hash");
    h
}

#[test]
fn a_terrain_read_back_from_a_scene_drives_the_same_bits_as_the_scene() {
    let _g = serial();
    // The hills scene: one heightfield, one surface, no primitives, so the export is
    // the whole terrain and the two worlds must agree exactly.
    let hills = create("hills");
    let e = export(hills);
    assert!(e.grid.nx >= 2 && e.primitives.is_empty());
    let (s, copy) = import(&e, true);
    ok(s, "import hills");
    assert_eq!(drive(hills, 3.0, -2.0), drive(copy, 3.0, -2.0));
    // The copy's own export is the same terrain again.
    let again = export(copy);
    assert_eq!(again.heights, e.heights);
    assert_eq!(again.surfaces, e.surfaces);
    for w in [hills, copy] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn surfaces_and_primitives_round_trip_through_the_export() {
    let _g = serial();
    // The demo scene has a friction map and ramps/boxes; per-vertex surfaces and the
    // primitives come back as they went in.
    let demo = create("demo");
    let e = export(demo);
    assert!(!e.primitives.is_empty(), "demo has primitives");
    assert!(
        e.surfaces.iter().any(|&s| s != e.surfaces[0]),
        "demo has several surfaces"
    );
    let (s, copy) = import(&e, true);
    ok(s, "import demo");
    let back = export(copy);
    assert_eq!(back.surfaces, e.surfaces);
    assert_eq!(back.primitives.len(), e.primitives.len());
    for (a, b) in back.primitives.iter().zip(&e.primitives) {
        assert_eq!(
            (a.kind, a.position, a.size, a.friction),
            (b.kind, b.position, b.size, b.friction)
        );
        // Ramps pass through heading <-> quaternion: equal to rounding.
        for (x, y) in a.rotation.iter().zip(b.rotation) {
            assert!(
                (x - y).abs() < 1e-12,
                "{:?} vs {:?}",
                a.rotation,
                b.rotation
            );
        }
    }
    for w in [demo, copy] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn a_custom_palette_reads_back_with_its_friction_and_a_standard_name_kept() {
    let _g = serial();
    let name = |s: &str| {
        let mut n = [0u8; 32];
        n[..s.len()].copy_from_slice(s.as_bytes());
        n
    };
    let e = Exported {
        grid: RcTerrainGrid {
            origin: [0.0, 0.0],
            cell_size: 2.0,
            nx: 3,
            ny: 2,
            ..Default::default()
        },
        heights: vec![0.0; 6],
        surfaces: vec![0, 0, 1, 1, 2, 2],
        palette: vec![
            RcSurface {
                friction: 1.0,
                name: name("asphalt"),
            },
            RcSurface {
                friction: 0.05,
                name: name("ice"),
            },
            RcSurface {
                friction: 0.33,
                name: name("moon dust"),
            },
        ],
        primitives: Vec::new(),
    };
    let (s, w) = import(&e, true);
    ok(s, "import");
    let back = export(w);
    assert_eq!(back.surfaces, e.surfaces);
    let got: Vec<(f64, String)> = back
        .palette
        .iter()
        .map(|p| {
            let n = p.name.iter().position(|&b| b == 0).unwrap_or(32);
            (
                p.friction,
                String::from_utf8_lossy(&p.name[..n]).into_owned(),
            )
        })
        .collect();
    assert_eq!(
        got,
        vec![
            (1.0, "asphalt".into()),
            (0.05, "ice".into()),
            (0.33, "custom".into())
        ]
    );
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn a_palette_given_without_surfaces_is_checked_and_covers_the_ground_and_a_bad_outside_is_named() {
    let _g = serial();
    let mut name = [0u8; 32];
    name[..4].copy_from_slice(b"glue");
    let e = Exported {
        grid: RcTerrainGrid {
            origin: [0.0, 0.0],
            cell_size: 2.0,
            nx: 3,
            ny: 2,
            ..Default::default()
        },
        heights: vec![0.0; 6],
        surfaces: vec![0; 6],
        palette: vec![RcSurface {
            friction: 1.5,
            name,
        }],
        primitives: Vec::new(),
    };
    for with_surfaces in [false, true] {
        let (s, _) = import(&e, with_surfaces);
        expect(s, RcStatus::InvalidArgument, "Kf 1.5");
        assert!(
            message().contains("palette: surface 0 has Kf 1.5"),
            "surfaces {with_surfaces}: {}",
            message()
        );
    }
    // A good palette without surfaces is accepted, and its first surface is the ground's
    // everywhere (as for a mesh without triangle surfaces), not the standard asphalt.
    let good = Exported {
        palette: vec![RcSurface {
            friction: 0.5,
            name,
        }],
        ..e
    };
    let (s, w) = import(&good, false);
    ok(s, "a good palette, no surfaces");
    let back = export(w);
    let kf: Vec<f64> = back.palette.iter().map(|p| p.friction).collect();
    assert_eq!(kf, vec![0.5], "the ground's palette is the one given");
    assert_eq!(
        back.surfaces,
        vec![0; 6],
        "every vertex on its first surface"
    );
    // `outside` past the palette: the message names `outside`, not a made-up cell.
    let map = RcSurfaceMap {
        origin: [0.0, 0.0],
        cell_size: 1.0,
        nx: 1,
        ny: 1,
        outside: 6,
    };
    // SAFETY: a live struct of its size and one cell; null palette (the standard one).
    let s = unsafe {
        rc_world_set_surface_map(
            w,
            &map,
            std::mem::size_of::<RcSurfaceMap>(),
            [0u8].as_ptr(),
            1,
            std::ptr::null(),
            0,
            0,
        )
    };
    expect(s, RcStatus::InvalidArgument, "outside 6");
    assert!(
        message().contains("`outside` names surface 6"),
        "{}",
        message()
    );
    assert!(
        !message().contains("cell 18446744073709551615"),
        "{}",
        message()
    );
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn a_car_parks_on_a_raised_flat_heightfield_as_high_above_it_as_on_flat_ground() {
    let _g = serial();
    let lift = 1.5;
    let e = Exported {
        grid: RcTerrainGrid {
            origin: [-50.0, -50.0],
            cell_size: 2.0,
            nx: 51,
            ny: 51,
            ..Default::default()
        },
        heights: vec![lift; 51 * 51],
        surfaces: Vec::new(),
        palette: Vec::new(),
        primitives: Vec::new(),
    };
    let (s, raised) = import(&e, false);
    ok(s, "import flat");
    let flat = create("flat");
    let rest_z = |w: RcWorld| {
        ok(rc_world_set_vehicle_count(w, 1), "count");
        ok(rc_vehicle_place(w, 0, 0.5, 0.5, 0.0, 0.0), "place");
        ok(rc_world_step(w, 1.0 / 240.0, 240 * 5), "settle");
        let mut st = RcVehicleState::default();
        // SAFETY: valid struct and size.
        ok(
            unsafe { rc_vehicle_get_state(w, 0, &mut st, std::mem::size_of::<RcVehicleState>()) },
            "state",
        );
        st.position[2]
    };
    let (z_raised, z_flat) = (rest_z(raised), rest_z(flat));
    // Same springs on the same level ground 1.5 m up: the rest height is 1.5 m higher,
    // to rounding of the larger coordinates (and the 5 s of settling left, nanometres).
    assert!(
        (z_raised - z_flat - lift).abs() < 1e-6,
        "raised {z_raised} vs flat {z_flat}"
    );
    for w in [raised, flat] {
        ok(rc_world_destroy(w), "destroy");
    }
}

/// A change that makes good terrain data bad.
type Spoil = Box<dyn Fn(&mut Exported)>;

#[test]
fn bad_terrain_data_is_refused_with_its_code_and_a_message() {
    let _g = serial();
    let good = Exported {
        grid: RcTerrainGrid {
            origin: [0.0, 0.0],
            cell_size: 1.0,
            nx: 4,
            ny: 3,
            ..Default::default()
        },
        heights: vec![0.0; 12],
        surfaces: vec![0; 12],
        palette: Vec::new(),
        primitives: vec![RcPrimitive {
            kind: RC_PRIMITIVE_BOX as f64,
            position: [1.0, 1.0, 0.5],
            rotation: [0.0, 0.0, 0.0, 1.0],
            size: [0.5, 0.5, 0.5],
            friction: 0.9,
        }],
    };
    let (s, w) = import(&good, true);
    ok(s, "the good terrain");
    ok(rc_world_destroy(w), "destroy");

    let cases: Vec<(&str, Spoil, RcStatus, &str)> = vec![
        (
            "too few heights",
            Box::new(|e| {
                e.heights.pop();
            }),
            RcStatus::InvalidArgument,
            "heights",
        ),
        (
            "NaN height",
            Box::new(|e| e.heights[5] = f64::NAN),
            RcStatus::InvalidArgument,
            "sample 5",
        ),
        (
            "one column",
            Box::new(|e| {
                e.grid.nx = 1;
                e.heights.truncate(3);
                e.surfaces.truncate(3);
            }),
            RcStatus::InvalidArgument,
            "2x2",
        ),
        (
            "zero cell size",
            Box::new(|e| e.grid.cell_size = 0.0),
            RcStatus::InvalidArgument,
            "cell size",
        ),
        (
            "unknown surface",
            Box::new(|e| e.surfaces[7] = 6),
            RcStatus::InvalidArgument,
            "surfaces",
        ),
        (
            "unknown primitive kind",
            Box::new(|e| e.primitives[0].kind = 7.0),
            RcStatus::InvalidArgument,
            "primitive 0",
        ),
        (
            "flat box",
            Box::new(|e| e.primitives[0].size[2] = 0.0),
            RcStatus::InvalidArgument,
            "primitive 0",
        ),
        (
            "friction above 1",
            Box::new(|e| e.primitives[0].friction = 1.5),
            RcStatus::InvalidArgument,
            "friction",
        ),
        (
            "NaN box centre",
            Box::new(|e| e.primitives[0].position[0] = f64::NAN),
            RcStatus::InvalidArgument,
            "primitive 0",
        ),
    ];
    for (what, spoil, code, needle) in cases {
        let mut e = Exported {
            grid: good.grid,
            heights: good.heights.clone(),
            surfaces: good.surfaces.clone(),
            palette: good.palette.clone(),
            primitives: good.primitives.clone(),
        };
        spoil(&mut e);
        let (s, _) = import(&e, true);
        assert_eq!(s, code, "{what}: {}", message());
        assert!(
            message().contains(needle),
            "{what}: message `{}` lacks `{needle}`",
            message()
        );
    }

    // Pointers and sizes.
    let g = &good.grid;
    let gs = std::mem::size_of::<RcTerrainGrid>();
    let ps = std::mem::size_of::<RcPrimitive>();
    let h = good.heights.as_ptr();
    let p = good.primitives.as_ptr();
    let mut w = 0;
    // SAFETY: every non-null pointer addresses what its length says.
    unsafe {
        let null_g: *const RcTerrainGrid = std::ptr::null();
        let null_h: *const f64 = std::ptr::null();
        let null = std::ptr::null::<u8>();
        let null_p: *const RcPrimitive = std::ptr::null();
        let null_s: *const RcSurface = std::ptr::null();
        let ss = std::mem::size_of::<RcSurface>();
        assert_eq!(
            rc_world_create_heightfield(
                null_g, gs, h, 12, null, null_s, 0, ss, null_p, 0, ps, &mut w
            ),
            RcStatus::NullPointer
        );
        assert_eq!(
            rc_world_create_heightfield(
                g,
                gs - 8,
                h,
                12,
                null,
                null_s,
                0,
                ss,
                null_p,
                0,
                ps,
                &mut w
            ),
            RcStatus::WrongSize
        );
        assert_eq!(
            rc_world_create_heightfield(
                g, gs, null_h, 12, null, null_s, 0, ss, null_p, 0, ps, &mut w
            ),
            RcStatus::NullPointer
        );
        assert_eq!(
            rc_world_create_heightfield(g, gs, h, 12, null, null_s, 0, ss, null_p, 1, ps, &mut w),
            RcStatus::NullPointer
        );
        assert_eq!(
            rc_world_create_heightfield(g, gs, h, 12, null, null_s, 0, ss, p, 1, ps + 8, &mut w),
            RcStatus::WrongSize
        );
        assert_eq!(
            rc_world_create_heightfield(
                g,
                gs,
                h,
                12,
                null,
                null_s,
                0,
                ss,
                p,
                1,
                ps,
                std::ptr::null_mut()
            ),
            RcStatus::NullPointer
        );
        let huge = RcTerrainGrid {
            nx: u32::MAX,
            ny: u32::MAX,
            ..*g
        };
        assert_eq!(
            rc_world_create_heightfield(
                &huge, gs, h, 12, null, null_s, 0, ss, null_p, 0, ps, &mut w
            ),
            RcStatus::InvalidArgument
        );
    }
}

#[test]
fn random_terrain_data_is_refused_or_driven_on_never_crashed() {
    let _g = serial();
    let mut rng = Rng(0x7e44_a1d5_0b1c_9e37, false);
    let cases = fuzz_cases();
    let (mut made, mut refused) = (0, 0);
    for case in 0..cases {
        // Half the cases hostile throughout, half with only their shape and sizes random.
        rng.1 = rng.below(2) == 0;
        let nx = [0, 1, 2, 3, 8, 17][rng.below(6) as usize];
        let ny = [0, 1, 2, 5, 9][rng.below(5) as usize];
        let n = nx * ny;
        let cell = [rng.value(4.0), 0.5, 2.0, 1e-9, 1e9, 1.0][rng.below(6) as usize];
        let e = Exported {
            grid: RcTerrainGrid {
                origin: [rng.value(50.0), rng.value(50.0)],
                cell_size: cell,
                nx: nx as u32,
                ny: ny as u32,
                ..Default::default()
            },
            heights: (0..n)
                .map(|_| {
                    if rng.below(40) == 0 {
                        rng.value(1e3)
                    } else {
                        rng.value(3.0)
                    }
                })
                .collect(),
            surfaces: (0..n)
                .map(|_| rng.below(if rng.1 { 7 } else { 6 }) as u8)
                .collect(),
            palette: Vec::new(),
            primitives: (0..rng.below(3))
                .map(|_| RcPrimitive {
                    kind: rng.below(if rng.1 { 3 } else { 2 }) as f64,
                    position: [rng.value(20.0), rng.value(20.0), rng.value(2.0)],
                    rotation: [
                        rng.value(1.0),
                        rng.value(1.0),
                        rng.value(1.0),
                        rng.value(1.0),
                    ],
                    size: [rng.value(5.0), rng.value(5.0), rng.value(2.0)],
                    friction: rng.unit() * if rng.1 { 1.2 } else { 1.0 },
                })
                .collect(),
        };
        let (s, w) = import(&e, rng.below(2) == 0);
        match s {
            RcStatus::Ok => {
                made += 1;
                // Drive a car on whatever was accepted.
                let (x, y) = (e.grid.origin[0] + 1.0, e.grid.origin[1] + 1.0);
                drive_on_and_destroy(w, x, y, 0.5, &format!("case {case}"));
            }
            RcStatus::InvalidArgument | RcStatus::WrongSize => {
                refused += 1;
                assert!(
                    !message().is_empty(),
                    "case {case}: a refusal without a message"
                );
            }
            other => panic!("case {case}: {other:?}: {}", message()),
        }
    }
    eprintln!("random terrains: {made} made and driven on, {refused} refused");
    // Both outcomes must occur, or the generator tests only one path.
    assert!(
        made > cases / 20 && refused > cases / 20,
        "made {made}, refused {refused}"
    );
}
