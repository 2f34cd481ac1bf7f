//! Driving on a triangle mesh: the same car on a heightfield and on that heightfield's
//! mesh, a bridge a car drives over and under, a wall it cannot drive through, and a
//! drop off a deck.

mod common;
use common::*;
use rollcage::{
    scenes, Controls, Ground, Primitive, Surface, Terrain, TriangleMesh, Vec3, Vehicle,
    VehicleParams,
};

/// A bridge deck 0.3 m thick, its top at 3 m, 20 m long along x and 6 m wide: 2.7 m
/// of clearance under it, more than the mesh's 1 m thickness and a sedan's 1.45 m.
const DECK: (Vec3, Vec3) = (Vec3::new(-10.0, -3.0, 2.7), Vec3::new(10.0, 3.0, 3.0));

#[test]
fn a_car_on_the_mesh_of_a_heightfield_drives_the_heightfield_run() {
    let hills = scenes::hills(65, 128.0, 1.5);
    let Ground::Heightfield(hf) = hills.ground() else {
        panic!("the hills scene is a heightfield")
    };
    let mesh = Terrain::mesh(TriangleMesh::from_heightfield(hf).unwrap());
    let controls = Controls {
        throttle: 0.7,
        steer: 0.15,
        ..Controls::default()
    };
    let mut a = Vehicle::new(VehicleParams::sedan()).unwrap();
    a.place_on_ground(&hills, -19.3, -10.7, 0.3, 0.0);
    let mut b = Vehicle::new(VehicleParams::sedan()).unwrap();
    b.place_on_ground(&mesh, -19.3, -10.7, 0.3, 0.0);
    let spawn = (a.state.position_w - b.state.position_w).length();
    // The same spawn but for the rounding of one cast on each (1e-15 m).
    assert!(spawn < 1e-12, "spawns {spawn:e} m apart");
    let mut worst: f64 = 0.0;
    for _ in 0..5 {
        hold(&mut a, &hills, controls, 1.0);
        hold(&mut b, &mesh, controls, 1.0);
        worst = worst.max((a.state.position_w - b.state.position_w).length());
    }
    // The same triangles cast with different arithmetic (a plane through a corner, a
    // barycentric test): rounding differences of 1e-15 m, which a damped car does
    // not amplify past a micrometre in 5 s of driving over 1.5 m hills.
    assert!(
        worst < 1e-6,
        "mesh run strayed {worst:e} m from the heightfield run"
    );
    assert!(
        a.state.speed() > 8.0,
        "the car drove: {} m/s",
        a.state.speed()
    );
}

#[test]
fn a_car_parked_on_a_bridge_deck_rests_on_it_with_its_weight_on_the_wheels() {
    let terrain = mesh_ground_and(&[DECK]);
    let params = VehicleParams::sedan();
    let on_deck = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 6.0);
    let on_flat = settled(params.clone(), &Terrain::flat(), 0.0, 0.0, 0.0, 6.0);
    let rise = on_deck.state.position_w.z - on_flat.state.position_w.z;
    // The deck top is 3 m above the ground; the same springs give the same sag (1 mm
    // for the residual settle).
    assert!(
        (rise - 3.0).abs() < 1e-3,
        "rests {rise} m above the flat-ground car"
    );
    let total: f64 = on_deck.state.wheels.iter().map(|w| w.load).sum();
    let weight = params.mass * params.gravity_w.length();
    // Vertical equilibrium after 6 s of damped settle: within 0.5 %.
    assert!(
        (total - weight).abs() < 5e-3 * weight,
        "wheels carry {total} N of {weight} N"
    );
    assert_eq!(on_deck.state.chassis_contacts, 0, "only the wheels touch");
}

#[test]
fn a_car_drives_under_a_bridge_on_the_ground_below_it() {
    let terrain = mesh_ground_and(&[DECK]);
    let flat = Terrain::flat();
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    // Placed on flat ground, since the topmost surface at the spawn is not the deck
    // but the spawn must be on the ground: the car starts 25 m before the bridge.
    car.place_on_ground(&flat, -35.0, 0.0, 0.0, 0.0);
    let mut reference = car.clone();
    let full = Controls {
        throttle: 1.0,
        ..Controls::default()
    };
    car.set_controls(full).unwrap();
    reference.set_controls(full).unwrap();
    let mut worst: f64 = 0.0;
    let mut passed_under = false;
    // 5.5 s at full throttle: about 53 m, to x = 18, well inside the 60 m ground.
    for _ in 0..(5.5 / DT) as u32 {
        car.step(&terrain, DT).unwrap();
        reference.step(&flat, DT).unwrap();
        worst = worst.max((car.state.position_w - reference.state.position_w).length());
        passed_under |= car.state.position_w.x.abs() < 8.0;
    }
    assert!(
        passed_under && car.state.position_w.x > 15.0,
        "drove through"
    );
    // The mesh floor is the plane z = 0 cast with other arithmetic; the deck 2.7 m up
    // is never touched, so the run stays on the flat-ground run to rounding.
    assert!(worst < 1e-6, "strayed {worst:e} m from the flat-ground run");
}

#[test]
fn a_car_driven_into_a_wall_stops_at_its_face() {
    // A wall 1 m thick and 2 m high across the road, its face at x = 20.
    let wall = (Vec3::new(20.0, -10.0, 0.0), Vec3::new(21.0, 10.0, 2.0));
    let terrain = mesh_ground_and(&[wall]);
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    let front = car
        .model()
        .chassis_points_b()
        .iter()
        .map(|p| p.x)
        .fold(f64::MIN, f64::max);
    let mut nearest: f64 = 0.0;
    let mut fastest: f64 = 0.0;
    car.set_controls(Controls {
        throttle: 1.0,
        ..Controls::default()
    })
    .unwrap();
    for _ in 0..(6.0 / DT) as u32 {
        car.step(&terrain, DT).unwrap();
        nearest = nearest.max(car.state.position_w.x + front);
        fastest = fastest.max(car.state.speed());
    }
    assert!(fastest > 10.0, "it hit the wall at speed: {fastest} m/s");
    // The chassis spring gives up to its 0.1 m depth and the stop of the approach
    // holds it there: the nose never gets more than 0.15 m into the wall.
    assert!(nearest < 20.15, "the nose reached x = {nearest} m");
    assert!(car.state.position_w.x < 20.0, "and the car stayed in front");
}

#[test]
fn a_car_driven_off_the_end_of_a_deck_lands_on_the_ground_and_drives_on() {
    let terrain = mesh_ground_and(&[DECK]);
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, -5.0, 0.0, 0.0, 0.0);
    let mut airborne = false;
    let mut lowest_chassis = f64::INFINITY;
    car.set_controls(Controls {
        throttle: 0.6,
        ..Controls::default()
    })
    .unwrap();
    for _ in 0..(7.0 / DT) as u32 {
        car.step(&terrain, DT).unwrap();
        airborne |= car.state.airborne();
        if car.state.position_w.x > 15.0 {
            let s = car.state;
            for p in car.model().chassis_points_b() {
                lowest_chassis = lowest_chassis.min((s.position_w + s.rotation_wb.rotate(*p)).z);
            }
        }
    }
    let s = car.state;
    assert!(airborne, "it left the deck");
    assert!(
        s.position_w.x > 25.0 && !s.airborne() && s.forward_speed() > 3.0,
        "and drove on: {:?} at {} m/s",
        s.position_w,
        s.forward_speed()
    );
    // A 3 m drop: the chassis may touch down (the spring gives up to 0.1 m), but no
    // part of the body ends up under the ground it landed on.
    assert!(lowest_chassis > -0.1, "the body sank to {lowest_chassis} m");
    assert!(
        s.position_w.z < 1.5,
        "on the ground, not the deck: z = {}",
        s.position_w.z
    );
}

#[test]
fn on_the_overpass_scene_a_car_drives_over_the_deck_and_another_under_it() {
    let terrain = scenes::overpass();
    let params = VehicleParams::sedan();
    let ride = settled(params.clone(), &Terrain::flat(), 0.0, 0.0, 0.0, 3.0)
        .state
        .position_w
        .z;
    let go = Controls {
        throttle: 0.5,
        ..Controls::default()
    };
    // Over: from the origin along +x, up the ramp, across the deck, down again.
    let mut over = Vehicle::new(params.clone()).unwrap();
    over.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    over.set_controls(go).unwrap();
    let mut on_deck = Vec::new();
    for _ in 0..(14.0 / DT) as u32 {
        over.step(&terrain, DT).unwrap();
        let p = over.state.position_w;
        if (42.0..58.0).contains(&p.x) {
            on_deck.push(p.z);
        }
        // 10 m before the ground's edge at x = 130 (past it there is no ground).
        if p.x > 120.0 {
            break;
        }
    }
    assert!(!on_deck.is_empty(), "it reached the deck");
    // On the deck the car rides 4.5 m above its ground height; 2.5 cm for the pitch
    // and bounce left from the crest of the ramp and from the bumper scraping the
    // ramp's foot (at x = 14: its 10 degrees exceed the sedan's approach angle), which
    // the chassis dampers take out (measured 1.96 cm with explicit dampers, 2.04 cm
    // with the implicit ones).
    for z in &on_deck {
        assert!((z - (4.5 + ride)).abs() < 0.025, "on the deck at z = {z}");
    }
    let p = over.state.position_w;
    assert!(p.x > 90.0 && (p.z - ride).abs() < 0.02, "down again: {p:?}");
    // Under: from (50, -40) along +y, between the ramps' ends, under the deck.
    let mut under = Vehicle::new(params).unwrap();
    under.place_on_ground(&terrain, 50.0, -40.0, core::f64::consts::FRAC_PI_2, 0.0);
    under.set_controls(go).unwrap();
    let mut highest: f64 = 0.0;
    for _ in 0..(10.0 / DT) as u32 {
        under.step(&terrain, DT).unwrap();
        highest = highest.max(under.state.position_w.z);
    }
    let p = under.state.position_w;
    assert!(p.y > 10.0, "it passed under: {p:?}");
    // On the ground all the way (the same 2 cm): the deck 4 m up never touches it.
    assert!(highest < ride + 0.02, "rose to {highest} m");
    assert_eq!(under.state.chassis_contacts, 0);
}

#[test]
fn a_ramp_placed_on_a_mesh_floor_rises_as_it_does_on_flat_ground() {
    let ramp = Primitive::ramp(Vec3::ZERO, 0.3, 10.0, 4.0, 2.0, Surface::GRAVEL).unwrap();
    let on_mesh = mesh_ground_and(&[]).with_primitive(ramp.clone());
    let on_flat = Terrain::flat().with_primitive(ramp);
    for (x, y) in [
        (2.0, 0.5),
        (5.0, 1.0),
        (8.0, 3.0),
        (-3.0, 0.0),
        (20.0, 20.0),
    ] {
        let (a, b) = (on_mesh.sample(x, y).unwrap(), on_flat.sample(x, y).unwrap());
        // The ramp's top face or the floor at z = 0, whichever is higher: the same
        // faces cast from the same height, to rounding.
        assert!(
            (a.height - b.height).abs() < 1e-12,
            "({x}, {y}): {a:?} vs {b:?}"
        );
        assert_eq!(a.friction, b.friction);
    }
}

/// A flat mesh road along x, 400 m long: asphalt for x < 0, ice beyond, as two
/// triangles each with a surface of their own.
fn asphalt_then_ice() -> Terrain {
    let v = vec![
        Vec3::new(-200.0, -20.0, 0.0),
        Vec3::new(0.0, -20.0, 0.0),
        Vec3::new(0.0, 20.0, 0.0),
        Vec3::new(-200.0, 20.0, 0.0),
        Vec3::new(200.0, -20.0, 0.0),
        Vec3::new(200.0, 20.0, 0.0),
    ];
    let t = vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]];
    let mesh = TriangleMesh::new(v, t)
        .unwrap()
        .with_surfaces(vec![Surface::ASPHALT, Surface::ICE], vec![0, 0, 1, 1])
        .unwrap();
    Terrain::mesh(mesh)
}

#[test]
fn each_triangle_of_a_mesh_brings_its_own_surface_and_ice_lengthens_the_stop() {
    let terrain = asphalt_then_ice();
    // No air drag, so the tyres alone stop the car.
    let params = VehicleParams {
        drag_constant: 0.0,
        ..VehicleParams::sedan()
    };
    // Parked on each half: the wheels report the surface under them.
    for (x, kf) in [
        (-50.0, Surface::ASPHALT.friction),
        (50.0, Surface::ICE.friction),
    ] {
        let car = settled(params.clone(), &terrain, x, 0.0, 0.0, 1.0);
        assert!(car.state.wheels.iter().all(|w| w.surface_friction == kf));
    }
    // Braking from 10 m/s on the ice: the friction circle caps the four tyres at
    // mu * m g together (rolling resistance inside the cap), mu = tyre grip * Kf, so the
    // stop is v^2 / (2 mu g) and never shorter than that less one step's travel; 3 %
    // above it for the steps the brake takes to build.
    let v0 = 10.0;
    let mut car = Vehicle::new(params.clone()).unwrap();
    car.place_on_ground(&terrain, 20.0, 0.0, 0.0, 0.0);
    car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
    car.set_controls(Controls {
        brake: 1.0,
        ..Controls::default()
    })
    .unwrap();
    let start = car.state.position_w.x;
    for _ in 0..(20.0 / DT) as u32 {
        car.step(&terrain, DT).unwrap();
        if car.state.forward_speed() < 0.01 {
            break;
        }
    }
    let stop = car.state.position_w.x - start;
    let mu = params.tyre_grip * Surface::ICE.friction;
    let want = v0 * v0 / (2.0 * mu * params.gravity_w.length());
    assert!(
        stop > want - v0 * DT && stop < 1.03 * want,
        "stopped in {stop} m, v^2 / (2 mu g) = {want} m"
    );
}

#[test]
fn a_car_placed_below_the_deck_rests_on_the_road_under_it() {
    let terrain = scenes::overpass();
    let ride = settled(VehicleParams::sedan(), &Terrain::flat(), 0.0, 0.0, 0.0, 3.0)
        .state
        .position_w
        .z;
    // At (50, 0) the topmost ground is the deck's top, 4.5 m up; below 4 m (the deck's
    // underside) it is the road. Each spawn rests where it was put: after 3 s of
    // settling, at its ride height above that ground (1 mm for the settle).
    let mut on = Vehicle::new(VehicleParams::sedan()).unwrap();
    on.place_on_ground(&terrain, 50.0, 0.0, 0.0, 0.0);
    let mut under = Vehicle::new(VehicleParams::sedan()).unwrap();
    under.place_on_ground_below(&terrain, 50.0, 0.0, 3.9, 0.0, 0.0);
    for car in [&mut on, &mut under] {
        hold(car, &terrain, Controls::default(), 3.0);
    }
    assert!((on.state.position_w.z - (4.5 + ride)).abs() < 1e-3);
    assert!((under.state.position_w.z - ride).abs() < 1e-3);
    assert_eq!(under.state.chassis_contacts, 0, "clear of the deck above");
    // The samples behind the spawns: the deck's top from above, the road from 3.9 m.
    assert_eq!(terrain.sample(50.0, 0.0).unwrap().height, 4.5);
    assert_eq!(terrain.sample_below(50.0, 0.0, 3.9).unwrap().height, 0.0);
    assert!(
        terrain.sample_below(50.0, 0.0, -1.0).is_none(),
        "nothing under the road"
    );
    assert!(terrain.sample_below(50.0, 0.0, f64::NAN).is_none());
}

#[test]
fn a_car_dropped_on_its_roof_onto_a_deck_thinner_than_a_steps_fall_lands_on_it() {
    // A deck 5 cm thick, its top 3 m up, and the sedan upside down (its wheels up, so
    // only the chassis meets the deck) dropped from 20 m above it: it arrives at
    // sqrt(2 g 20) = 19.8 m/s, 0.33 m a step at 1/60 s, so a point tested only where
    // each step leaves it goes from above the deck to below it. The path through the
    // deck's top is swept (the top is not a wall, but the step carries the point out
    // of the mesh again), and the car ends on the deck, not on the ground 3 m below
    // (without that, 8 of the ten drops below fell through to the ground).
    let top = 3.0;
    let terrain = mesh_ground_and(&[(
        Vec3::new(-10.0, -10.0, top - 0.05),
        Vec3::new(10.0, 10.0, top),
    )]);
    for k in 0..10 {
        // Ten starting heights a tenth of a step's fall apart, so the roof meets the
        // deck at ten depths within a step.
        let drop = 20.0 + 0.033 * k as f64;
        let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
        car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
        car.state.rotation_wb =
            rollcage::Quat::from_yaw_pitch_roll(0.0, 0.0, core::f64::consts::PI);
        car.state.position_w = Vec3::new(0.0, 0.0, top + drop);
        for _ in 0..(4.0 * 60.0) as u32 {
            car.step(&terrain, 1.0 / 60.0).unwrap();
        }
        let z = car.state.position_w.z;
        // On its roof on the deck the centre of mass is under 1.5 m above the top (the
        // box is 1.3 m high); on the ground it would be below the deck's underside.
        assert!(
            z > top && z < top + 1.5,
            "drop {drop:.3} m: the car ends at z = {z:.3} m (deck top {top} m)"
        );
        assert!(
            car.state.velocity_w.length() < 0.1,
            "drop {drop:.3} m: still moving"
        );
    }
}
