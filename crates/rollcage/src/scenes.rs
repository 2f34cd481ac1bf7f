//! Canonical scenes shared by tests, examples, benchmarks, the viewer and the bindings,
//! so every face of rollcage drives on the same ground.

use crate::math::{cos, sin, Quat, Vec3};
use crate::terrain::{FrictionMap, Heightfield, Plane, Primitive, Surface, Terrain, TriangleMesh};

/// Palette index of each standard surface in [`FrictionMap::standard`].
pub mod surface_index {
    /// Dry asphalt.
    pub const ASPHALT: u8 = 0;
    /// Wet asphalt.
    pub const WET_ASPHALT: u8 = 1;
    /// Gravel.
    pub const GRAVEL: u8 = 2;
    /// Grass.
    pub const GRASS: u8 = 3;
    /// Snow.
    pub const SNOW: u8 = 4;
    /// Ice.
    pub const ICE: u8 = 5;
}

/// Gentle hills: `samples x samples` heights over a square of side `size` (m) centred
/// on the origin, a sum of three sine waves of about +-`amplitude` metres with
/// wavelengths of 1/2, 1/3 and 1/5 of the size (deterministic, no randomness).
pub fn hills(samples: usize, size: f64, amplitude: f64) -> Terrain {
    let cell = size / (samples - 1) as f64;
    let k = 2.0 * core::f64::consts::PI / size;
    let hf = Heightfield::from_fn(
        samples,
        samples,
        cell,
        [-0.5 * size, -0.5 * size],
        |x, y| {
            amplitude
                * (0.5 * sin(2.0 * k * x + 0.3) * cos(2.0 * k * y - 0.2)
                    + 0.3 * sin(3.0 * k * (x + y) + 1.1)
                    + 0.2 * cos(5.0 * k * x - 0.7) * sin(5.0 * k * y + 0.4))
        },
    )
    .expect("hills: valid grid");
    Terrain::heightfield(hf)
}

/// The benchmark scene of the batch issue: 256 x 256 samples over 512 m x 512 m,
/// hills of about +-2 m.
pub fn bench_hills() -> Terrain {
    hills(256, 512.0, 2.0)
}

/// A plane sloping by `angle` (rad, in [0, pi/2)) up towards +x, asphalt; another
/// angle is refused as [`Terrain::plane`] refuses its plane.
pub fn slope(angle: f64) -> Result<Terrain, crate::terrain::PlaneError> {
    Terrain::plane(Plane::slope(angle, 0.0))
}

/// A ramp for jumps on flat asphalt: its low edge at x = 0 across the x axis, climbing
/// `height` metres over `length` metres towards +x, 6 m wide.
pub fn ramp_jump(length: f64, height: f64) -> Terrain {
    Terrain::flat().with_primitive(
        Primitive::ramp(Vec3::ZERO, 0.0, length, 6.0, height, Surface::ASPHALT)
            .expect("ramp_jump: valid ramp"),
    )
}

/// The demo scene (the viewer's default): 240 m x 240 m centred on the origin, with
/// - gentle hills in the north-east quarter (x > 20, y > 20),
/// - a 15 degree slope to park on, rising towards +y for x in [-100, -60], y in [20, 60],
/// - a jump ramp at (20, -10) climbing 1.2 m over 8 m towards +x, with 60 m of flat
///   asphalt before it to run up and a flat landing strip after it,
/// - an ice patch for x in [-60, -20], y in [-60, -20] and gravel beside it,
/// - a 35 degree bank at x in [60, 80], y in [-100, -40], steep enough to roll a car.
///
/// The start point is the origin, facing +x, on flat asphalt.
pub fn demo() -> Terrain {
    let size = 240.0;
    let samples = 241;
    let cell = size / (samples - 1) as f64;
    let origin = [-0.5 * size, -0.5 * size];
    let slope_tan = crate::math::tan(15f64.to_radians());
    let bank_tan = crate::math::tan(35f64.to_radians());
    let hf = Heightfield::from_fn(samples, samples, cell, origin, |x, y| {
        let mut h = 0.0;
        if x > 20.0 && y > 20.0 {
            let k = 2.0 * core::f64::consts::PI / 60.0;
            let fade = ((x - 20.0).min(y - 20.0) / 20.0).min(1.0);
            h += fade * 2.0 * (sin(k * x) * cos(0.8 * k * y) + 0.5 * sin(1.7 * k * (x - y)));
        }
        if (-100.0..=-60.0).contains(&x) && y > 20.0 {
            // Climbs at 15 degrees from y = 20 to y = 60, then a plateau.
            h += slope_tan * (y.min(60.0) - 20.0);
        }
        if (60.0..=100.0).contains(&x) && (-100.0..=-40.0).contains(&y) {
            // A bank rising towards +x at 35 degrees, 20 m wide, then a plateau.
            h += bank_tan * (x.min(80.0) - 60.0);
        }
        h
    })
    .expect("demo: valid grid");
    let mut map = FrictionMap::standard(origin, cell, samples - 1, samples - 1)
        .expect("demo: valid friction grid");
    map.paint_rect(-60.0, -60.0, -20.0, -20.0, surface_index::ICE);
    map.paint_rect(-60.0, -80.0, -20.0, -60.0, surface_index::GRAVEL);
    map.paint_rect(20.0, 20.0, 120.0, 120.0, surface_index::GRASS);
    let ramp = Primitive::ramp(
        Vec3::new(20.0, -10.0, 0.0),
        0.0,
        8.0,
        5.0,
        1.2,
        Surface::ASPHALT,
    )
    .expect("demo: valid ramp");
    let kerb = Primitive::cuboid(
        Vec3::new(30.0, 10.0, 0.05),
        Vec3::new(10.0, 0.3, 0.1),
        Quat::IDENTITY,
        Surface::ASPHALT,
    )
    .expect("demo: valid kerb");
    Terrain::heightfield(hf)
        .with_friction_map(map)
        .expect("demo: valid friction map")
        .with_primitive(ramp)
        .with_primitive(kerb)
}

/// The overpass scene, a triangle mesh ([`TriangleMesh`]): flat ground 260 m square
/// centred on the origin (10 m squares), and a road bridge along +x, 8 m wide (y in [-4, 4]): a ramp
/// rising from x = 15 to a height of 4.5 m at x = 40, a deck from x = 40 to 60 (a slab
/// from 4.0 m to 4.5 m, its underside 4 m above the ground, so a car crossing along y
/// drives under it at x in (40, 60)), and a ramp down to the ground at x = 85. The ramps
/// and the deck are closed solids (their sides and ends face outwards); the ramps'
/// bottoms lie on the ground and are left open.
///
/// The start point is the origin, facing +x, 15 m before the ramp.
pub fn overpass() -> Terrain {
    // The ground: 26 x 26 squares of 10 m, two triangles each (drawn with a checker).
    let (cells, cell) = (26u32, 10.0);
    let half = 0.5 * cells as f64 * cell;
    let mut v = Vec::new();
    for j in 0..=cells {
        for i in 0..=cells {
            v.push(Vec3::new(
                i as f64 * cell - half,
                j as f64 * cell - half,
                0.0,
            ));
        }
    }
    let mut t: Vec<[u32; 3]> = Vec::new();
    for j in 0..cells {
        for i in 0..cells {
            let a = j * (cells + 1) + i;
            let (b, c, d) = (a + 1, a + cells + 2, a + cells + 1);
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    let (w, top, under) = (4.0, 4.5, 4.0);
    // A wedge from its low edge at x = x0 to its high end at x = x1 (x1 < x0 for the
    // ramp down): slope, two sides, the vertical end.
    let mut wedge = |x0: f64, x1: f64| {
        let b = v.len() as u32;
        v.extend([
            Vec3::new(x0, -w, 0.0),
            Vec3::new(x1, -w, 0.0),
            Vec3::new(x1, -w, top),
            Vec3::new(x0, w, 0.0),
            Vec3::new(x1, w, 0.0),
            Vec3::new(x1, w, top),
        ]);
        let mut faces = vec![
            [b, b + 2, b + 5],
            [b, b + 5, b + 3],     // slope
            [b, b + 1, b + 2],     // side y = -w
            [b + 3, b + 5, b + 4], // side y = +w
            [b + 1, b + 4, b + 5],
            [b + 1, b + 5, b + 2], // vertical end
        ];
        if x1 < x0 {
            // Mirrored along x: every face turns inside out, so flip each.
            for f in &mut faces {
                f.swap(1, 2);
            }
        }
        t.extend(faces);
    };
    wedge(15.0, 40.0);
    wedge(85.0, 60.0);
    // The deck: a box x in [40, 60], y in [-w, w], z in [under, top], faces outwards.
    crate::terrain::append_box(
        &mut v,
        &mut t,
        Vec3::new(40.0, -w, under),
        Vec3::new(60.0, w, top),
    );
    Terrain::mesh(TriangleMesh::new(v, t).expect("overpass: a valid mesh"))
}

/// Names of the scenes [`by_name`] builds.
pub const NAMES: [&str; 6] = ["flat", "hills", "slope15", "ramp_jump", "demo", "overpass"];

/// A scene by name (see [`NAMES`]).
pub fn by_name(name: &str) -> Option<Terrain> {
    match name {
        "flat" => Some(Terrain::flat()),
        "hills" => Some(bench_hills()),
        "slope15" => Some(slope(15f64.to_radians()).expect("15 degrees is a ground slope")),
        "ramp_jump" => Some(ramp_jump(10.0, 1.5)),
        "demo" => Some(demo()),
        "overpass" => Some(overpass()),
        _ => None,
    }
}

/// A canonical run: a scene, a car, a start and a control schedule, stepped a fixed
/// number of times. Tests pin the final state's [`crate::VehicleState::bit_hash`]
/// (natively, in wasm and from Python), so every face must reproduce it bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct CanonicalRun {
    /// Name, as used by tests and tools.
    pub name: &'static str,
    /// Scene name for [`by_name`].
    pub scene: &'static str,
    /// Preset name for [`crate::VehicleParams::preset`].
    pub preset: &'static str,
    /// Start: world x, y (m), yaw (rad), lift above the ground (m).
    pub spawn: [f64; 4],
    /// Initial forward speed (m/s).
    pub initial_speed: f64,
    /// Step (s).
    pub dt: f64,
    /// Number of steps.
    pub steps: u32,
    /// Controls for step `k`.
    pub controls: fn(u32) -> crate::Controls,
}

fn weave(k: u32) -> crate::Controls {
    let t = k as f64 / 240.0;
    crate::Controls {
        throttle: 0.7,
        steer: 0.3 * sin(0.7 * t),
        ..crate::Controls::default()
    }
}

fn run_up(k: u32) -> crate::Controls {
    crate::Controls::throttle(if k < 600 { 0.8 } else { 0.0 })
}

fn hard_left(_: u32) -> crate::Controls {
    crate::Controls {
        steer: 1.0,
        ..crate::Controls::default()
    }
}

fn park(k: u32) -> crate::Controls {
    crate::Controls {
        brake: if k > 120 { 1.0 } else { 0.0 },
        ..crate::Controls::default()
    }
}

fn tour(k: u32) -> crate::Controls {
    let t = k as f64 / 60.0;
    crate::Controls {
        throttle: if t < 8.0 { 0.9 } else { 0.0 },
        brake: if t > 12.0 { 0.8 } else { 0.0 },
        steer: 0.5 * sin(0.4 * t),
        handbrake: if (9.0..9.5).contains(&t) { 1.0 } else { 0.0 },
        reverse: false,
    }
}

fn cross_overpass(k: u32) -> crate::Controls {
    let t = k as f64 / 240.0;
    crate::Controls {
        throttle: 0.7,
        steer: 0.004 * sin(1.5 * t),
        ..crate::Controls::default()
    }
}

/// The canonical runs shared by every face's determinism tests.
pub const CANONICAL_RUNS: [CanonicalRun; 6] = [
    CanonicalRun {
        name: "hills_weave",
        scene: "hills",
        preset: "sedan",
        spawn: [0.0, 0.0, 0.4, 0.0],
        initial_speed: 0.0,
        dt: 1.0 / 240.0,
        steps: 2400,
        controls: weave,
    },
    CanonicalRun {
        name: "ramp_jump",
        scene: "ramp_jump",
        preset: "buggy",
        spawn: [-40.0, 0.0, 0.0, 0.0],
        initial_speed: 15.0,
        dt: 1.0 / 240.0,
        steps: 1440,
        controls: run_up,
    },
    CanonicalRun {
        name: "suv_rollover",
        scene: "flat",
        preset: "suv",
        spawn: [0.0, 0.0, 0.0, 0.0],
        initial_speed: 25.0,
        dt: 1.0 / 240.0,
        steps: 1920,
        controls: hard_left,
    },
    CanonicalRun {
        name: "park_on_slope",
        scene: "slope15",
        preset: "sedan",
        spawn: [0.0, 0.0, 0.0, 0.1],
        initial_speed: 0.0,
        dt: 1.0 / 120.0,
        steps: 1200,
        controls: park,
    },
    CanonicalRun {
        name: "demo_tour",
        scene: "demo",
        preset: "sedan",
        spawn: [0.0, 0.0, 0.0, 0.0],
        initial_speed: 0.0,
        dt: 1.0 / 60.0,
        steps: 1200,
        controls: tour,
    },
    CanonicalRun {
        name: "overpass_crossing",
        scene: "overpass",
        preset: "sedan",
        spawn: [0.0, 0.0, 0.0, 0.0],
        initial_speed: 0.0,
        dt: 1.0 / 240.0,
        steps: 2400,
        controls: cross_overpass,
    },
];

impl CanonicalRun {
    /// The model and initial state of this run on `terrain` (built from `self.scene`).
    pub fn start(&self, terrain: &Terrain) -> (crate::VehicleModel, crate::VehicleState) {
        let params = crate::VehicleParams::preset(self.preset).expect("canonical preset exists");
        let model = crate::VehicleModel::new(params).expect("canonical preset is valid");
        let [x, y, yaw, lift] = self.spawn;
        let mut state = crate::spawn_state(&model, terrain, x, y, yaw, lift);
        state.velocity_w = state.heading_w() * self.initial_speed;
        (model, state)
    }

    /// Runs it and returns the final state.
    pub fn run(&self) -> crate::VehicleState {
        let terrain = by_name(self.scene).expect("canonical scene exists");
        let (model, mut state) = self.start(&terrain);
        for k in 0..self.steps {
            let c = (self.controls)(k);
            model
                .step(&terrain, &mut state, &c, self.dt)
                .expect("canonical controls and dt are valid");
        }
        state
    }
}

/// Spawn pose of car `i` of a fleet of `n` for the batch benchmark on [`bench_hills`]:
/// a square grid over the central 360 m x 360 m (about 2.8 m apart at n = 16384), each
/// car facing +x rotated by a small per-car yaw. Returns world `(x, y, yaw)` (m, m, rad).
pub fn bench_fleet_spawn(i: usize, n: usize) -> (f64, f64, f64) {
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let (ix, iy) = (i % side, i / side);
    let span = 360.0;
    let step = span / side as f64;
    let x = -0.5 * span + (ix as f64 + 0.5) * step;
    let y = -0.5 * span + (iy as f64 + 0.5) * step;
    let yaw = 0.3 * sin(1.7 * i as f64);
    (x, y, yaw)
}

/// Driver inputs of car `i` at time `t` (s) in the batch benchmark: constant 40 %
/// throttle and a gently varying left turn, `steer = 0.3 + 0.05 sin(1.5 t + i)` (as a
/// fraction of full lock), so each car circles (radius of some tens of metres) and
/// stays on the terrain. The wobble is much faster than the circling, so it does not
/// drive the circle's centre away; the hills still make the circles drift, by about
/// 0.5 m/s, so a benchmark run should last at most about 60 s of simulated time
/// (the fleet starts at least 76 m from the grid's edge).
pub fn bench_fleet_controls(i: usize, t: f64) -> crate::controls::Controls {
    crate::controls::Controls {
        throttle: 0.4,
        steer: 0.3 + 0.05 * sin(1.5 * t + i as f64),
        ..crate::controls::Controls::default()
    }
}

/// Two sedans on flat ground with vehicle contact on, set up for a crash
/// ([`crash`]): the batch, the moving car and the parked one.
pub struct Crash {
    /// The two cars' batch (contact on).
    pub batch: crate::Batch,
    /// The car driven at the other (at rest on its wheels, with the given speed).
    pub moving: crate::VehicleId,
    /// The car at rest at the origin, facing +x.
    pub parked: crate::VehicleId,
    /// The moving car's direction of travel (world, unit): +x into the back, +y into
    /// the side.
    pub dir: Vec3,
    /// How far apart the two centres of mass are along `dir` when the boxes touch (m):
    /// the moving car's front plus the parked car's rear, or its half width.
    pub touch: f64,
}

/// A sedan at `speed` m/s into a parked sedan's back (`side` false, the two in line) or
/// into its side (`side` true, at right angles, aimed at its centre of mass), starting
/// `gap` m short of touching: the crashes of docs/reliability.md.
pub fn crash(side: bool, speed: f64, gap: f64) -> Crash {
    let mut batch = crate::Batch::new(std::sync::Arc::new(Terrain::flat()));
    let model = batch
        .add_model(crate::VehicleModel::new(crate::VehicleParams::sedan()).expect("a preset"))
        .expect("a first model");
    // The box's reach from the centre of mass, forward, backward and to the left (m,
    // body frame): its corners are chassis points.
    let pts = batch.models()[0].chassis_points_b();
    let reach = |f: fn(&Vec3) -> f64| pts.iter().map(f).fold(f64::MIN, f64::max);
    let (front, back, left) = (reach(|p| p.x), reach(|p| -p.x), reach(|p| p.y));
    let (dir, touch, yaw) = if side {
        (Vec3::Y, front + left, core::f64::consts::FRAC_PI_2)
    } else {
        (Vec3::X, front + back, 0.0)
    };
    let start = dir * -(touch + gap);
    let moving = batch
        .add_on_ground(model, start.x, start.y, yaw, 0.0)
        .expect("room for a car");
    let parked = batch
        .add_on_ground(model, 0.0, 0.0, 0.0, 0.0)
        .expect("room for a car");
    let mut s = batch.state(moving).expect("just added");
    s.velocity_w = dir * speed;
    batch.set_state(moving, s).expect("a finite state");
    batch.set_vehicle_contact(true);
    Crash {
        batch,
        moving,
        parked,
        dir,
        touch,
    }
}

/// A car resting on another's roof, on flat ground with vehicle contact on ([`stack`]):
/// the batch, the lower car and the upper one.
pub struct Stack {
    /// The two cars' batch (contact on).
    pub batch: crate::Batch,
    /// The car on the ground, at the origin facing +x.
    pub lower: crate::VehicleId,
    /// The car above it, facing +x.
    pub upper: crate::VehicleId,
}

/// A car of `upper` held 0.3 m above the roof of a car of `lower`, both at rest on
/// their wheels' ride heights at the origin facing +x, the upper one raised by the lower
/// body's height and 0.3 m: step it to let the upper car drop and settle (the stacks of
/// docs/reliability.md).
pub fn stack(lower: &crate::VehicleParams, upper: &crate::VehicleParams) -> Stack {
    let mut batch = crate::Batch::new(std::sync::Arc::new(Terrain::flat()));
    let model = |p: &crate::VehicleParams| crate::VehicleModel::new(p.clone()).expect("valid");
    let ml = batch.add_model(model(lower)).expect("a first model");
    let mu = batch.add_model(model(upper)).expect("a second model");
    let lower_id = batch
        .add_on_ground(ml, 0.0, 0.0, 0.0, 0.0)
        .expect("room for a car");
    let upper_id = batch
        .add_on_ground(mu, 0.0, 0.0, 0.0, 0.0)
        .expect("room for a car");
    let mut s = batch.state(upper_id).expect("just added");
    s.position_w.z += lower.chassis.half_extents.z * 2.0 + 0.3;
    batch.set_state(upper_id, s).expect("a finite state");
    batch.set_vehicle_contact(true);
    Stack {
        batch,
        lower: lower_id,
        upper: upper_id,
    }
}
