//! The wheel as a disc (`GroundPlaneReading::WheelDisc`, `Terrain::disc_cast`): where
//! its rim meets level ground, a slope, a kerb's edge and a mesh step, against the
//! geometry of a circle touching a line or a point; and cars on discs parked, rolling
//! over a kerb and off a ramp's end.

mod common;
use common::*;
use rollcage::{
    Controls, GroundPlaneReading, Heightfield, Plane, Primitive, Quat, Surface, Terrain, Vec3,
    Vehicle, VehicleParams, WHEEL_COUNT,
};

const R: f64 = 0.33;
const DOWN: Vec3 = Vec3::new(0.0, 0.0, -1.0);
const FORWARD: Vec3 = Vec3::new(1.0, 0.0, 0.0);

fn disc_params(mut p: VehicleParams) -> VehicleParams {
    p.readings.ground_plane = GroundPlaneReading::WheelDisc;
    p
}

#[test]
fn a_disc_on_level_ground_meets_it_where_the_ray_does() {
    // Plane, heightfield and mesh at z = 0, the mount 0.5 m up: the rim's lowest point
    // touches first, 0.5 m down (rounding only).
    let hf = Heightfield::from_fn(9, 9, 2.0, [-8.0, -8.0], |_, _| 0.0).unwrap();
    for terrain in [
        Terrain::flat(),
        Terrain::heightfield(hf),
        mesh_ground_and(&[]),
    ] {
        let mount = Vec3::new(0.3, 0.7, 0.5);
        let ray = terrain.raycast(mount, DOWN, 0.8).unwrap();
        let disc = terrain.disc_cast(mount, DOWN, FORWARD, R, 0.8).unwrap();
        assert!((ray.distance - 0.5).abs() < 1e-12, "{}", ray.distance);
        assert!(
            (disc.distance - ray.distance).abs() < 1e-12,
            "{}",
            disc.distance
        );
        assert!((disc.point - Vec3::new(0.3, 0.7, 0.0)).length() < 1e-12);
        assert!((disc.normal - Vec3::Z).length() < 1e-12);
    }
}

#[test]
fn a_disc_on_a_slope_rests_r_one_over_cos_minus_one_above_the_ray() {
    // A 20 degree slope climbing along the wheel's rolling direction. The centre sits a
    // radius from the plane along its normal, r / cos(a) above it vertically; the ray's
    // wheel bottom sits on it, so the disc stops r (1 / cos a - 1) = 1.2 cm sooner, and
    // touches uphill of the axis at r sin(a).
    let a = 20f64.to_radians();
    let plane = Plane::slope(a, 0.0);
    let hf = Heightfield::from_fn(21, 21, 0.5, [-5.0, -5.0], |x, _| x * a.tan()).unwrap();
    for terrain in [Terrain::plane(plane).unwrap(), Terrain::heightfield(hf)] {
        let mount = Vec3::new(0.2, 0.1, 0.2 * a.tan() + 0.5);
        let ray = terrain.raycast(mount, DOWN, 0.8).unwrap();
        let disc = terrain.disc_cast(mount, DOWN, FORWARD, R, 0.8).unwrap();
        let lift = R * (1.0 / a.cos() - 1.0);
        // Heightfield corners are rounded samples of the slope: 1e-12 m.
        assert!((ray.distance - 0.5).abs() < 1e-12);
        assert!(
            (ray.distance - disc.distance - lift).abs() < 1e-12,
            "{} {}",
            disc.distance,
            lift
        );
        assert!((disc.point.x - (mount.x + R * a.sin())).abs() < 1e-12);
        assert!((disc.normal - plane.normal).length() < 1e-12);
    }
}

#[test]
fn a_disc_meets_a_kerbs_edge_before_its_axis_reaches_it() {
    // A 10 cm kerb whose edge lies e = 0.2 m ahead of the axis, the mount 0.5 m up. The
    // ray sees the road (0.5 m down). The rim touches the edge when the centre is a
    // radius from it: the lowest point then lies r - sqrt(r^2 - e^2) below the edge's
    // height, s = 0.5 - 0.1 + r - sqrt(r^2 - e^2) down, with the normal from the edge to
    // the centre.
    let (h, e) = (0.1, 0.2);
    let mut kerb = Terrain::flat();
    kerb.add_primitive(
        Primitive::cuboid(
            Vec3::new(e + 1.0, 0.0, 0.0),
            Vec3::new(1.0, 2.0, h),
            Quat::IDENTITY,
            Surface::ASPHALT,
        )
        .unwrap(),
    );
    let mesh = mesh_ground_and(&[(Vec3::new(e, -2.0, -0.5), Vec3::new(e + 2.0, 2.0, h))]);
    for terrain in [kerb, mesh] {
        let mount = Vec3::new(0.0, 0.0, 0.5);
        let ray = terrain.raycast(mount, DOWN, 0.8).unwrap();
        assert!((ray.distance - 0.5).abs() < 1e-12);
        let disc = terrain.disc_cast(mount, DOWN, FORWARD, R, 0.8).unwrap();
        let c = (R * R - e * e).sqrt();
        let want = 0.5 - h + R - c;
        assert!(
            (disc.distance - want).abs() < 1e-12,
            "{} {}",
            disc.distance,
            want
        );
        assert!((disc.point - Vec3::new(e, 0.0, h)).length() < 1e-12);
        assert!((disc.normal - Vec3::new(-e / R, 0.0, c / R)).length() < 1e-12);
        // Turned sideways to the kerb (rolling along it), the disc's plane misses it.
        let along = terrain.disc_cast(mount, DOWN, Vec3::Y, R, 0.8).unwrap();
        assert!((along.distance - 0.5).abs() < 1e-12);
    }
}

#[test]
fn a_disc_overlapping_the_ground_at_its_start_is_fully_compressed() {
    // The kerb's edge 5 cm ahead and 4 cm above the mount: inside the disc's rim at the
    // start, as a ray's origin inside the ground, so distance 0.
    let mut t = Terrain::flat();
    t.add_primitive(
        Primitive::cuboid(
            Vec3::new(1.05, 0.0, 0.0),
            Vec3::new(1.0, 2.0, 0.54),
            Quat::IDENTITY,
            Surface::ASPHALT,
        )
        .unwrap(),
    );
    let hit = t
        .disc_cast(Vec3::new(0.0, 0.0, 0.5), DOWN, FORWARD, R, 0.8)
        .unwrap();
    assert_eq!(hit.distance, 0.0);
}

#[test]
fn a_parked_car_on_discs_rests_where_a_car_on_rays_does() {
    // On level ground the rim touches at the axis: the same rest height (the forces
    // differ only by rounding), both at the springs' static sag.
    let ray = settled(VehicleParams::sedan(), &Terrain::flat(), 0.0, 0.0, 0.3, 3.0);
    let disc = settled(
        disc_params(VehicleParams::sedan()),
        &Terrain::flat(),
        0.0,
        0.0,
        0.3,
        3.0,
    );
    assert!((ray.state.position_w - disc.state.position_w).length() < 1e-9);
    for i in 0..WHEEL_COUNT {
        assert!((ray.state.wheels[i].load - disc.state.wheels[i].load).abs() < 1e-6);
    }
}

/// Settles a car at `x0` on `terrain`, sets it moving at `speed` (m/s) towards +x and
/// lets it coast for `seconds`; returns the largest change of any wheel's compression
/// in one step (m) and the final x (m).
fn coast_across(
    terrain: &Terrain,
    params: VehicleParams,
    x0: f64,
    speed: f64,
    seconds: f64,
) -> (f64, f64) {
    let dt = 1.0 / 240.0;
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(terrain, x0, 0.0, 0.0, 0.0);
    car.step_n(terrain, dt, 240).unwrap();
    car.state.velocity_w = Vec3::new(speed, 0.0, 0.0);
    car.set_controls(Controls::default()).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..(seconds / dt) as usize {
        let before = car.state.wheels.map(|w| w.compression);
        car.step(terrain, dt).unwrap();
        for (w, b) in car.state.wheels.iter().zip(before) {
            worst = worst.max((w.compression - b).abs());
        }
    }
    (worst, car.state.position_w.x)
}

#[test]
fn a_car_on_discs_rolls_onto_a_kerb_without_a_step_in_its_springs() {
    // A 6 cm kerb across the road 3 m ahead, met at 2 m/s. A ray's wheel gets the whole
    // 6 cm of compression in the step its axis passes the edge; the disc's rim meets
    // the edge first and climbs it over about sqrt(r^2 - (r - h)^2) = 19 cm of travel,
    // 0.1 s, so no step changes a spring by more than a third of the kerb's height.
    let h = 0.06;
    let mut t = Terrain::flat();
    t.add_primitive(
        Primitive::cuboid(
            Vec3::new(13.0, 0.0, 0.0),
            Vec3::new(10.0, 10.0, h),
            Quat::IDENTITY,
            Surface::ASPHALT,
        )
        .unwrap(),
    );
    let (ray_jump, ray_x) = coast_across(&t, VehicleParams::sedan(), 0.0, 2.0, 3.0);
    let (disc_jump, disc_x) = coast_across(&t, disc_params(VehicleParams::sedan()), 0.0, 2.0, 3.0);
    // Both cars climbed it (the front axle 1.4 m ahead of the centre, the kerb at 3 m).
    assert!(ray_x > 3.0 && disc_x > 3.0, "{ray_x} {disc_x}");
    assert!(ray_jump > 0.9 * h, "the ray's wheel jumps by {ray_jump}");
    assert!(disc_jump < h / 3.0, "the disc's wheel jumps by {disc_jump}");
}

#[test]
fn a_disc_leaves_ground_more_than_sixty_degrees_round_its_rim_to_the_chassis() {
    // A 20 cm kerb, the mount 0.5 m up, the edge e ahead: the rim meets it at the angle
    // asin(e / r) from the axis, before the road below. At e = 0.28 m (58 degrees) it is
    // taken; at e = 0.30 m (65 degrees) the disc falls past it to the road, 0.5 m down.
    let kerb_at = |e: f64| {
        let mut t = Terrain::flat();
        t.add_primitive(
            Primitive::cuboid(
                Vec3::new(e + 1.0, 0.0, 0.0),
                Vec3::new(1.0, 2.0, 0.2),
                Quat::IDENTITY,
                Surface::ASPHALT,
            )
            .unwrap(),
        );
        t.disc_cast(Vec3::new(0.0, 0.0, 0.5), DOWN, FORWARD, R, 0.8)
            .unwrap()
    };
    let near = kerb_at(0.28);
    assert!((near.distance - (0.3 + R - (R * R - 0.28f64.powi(2)).sqrt())).abs() < 1e-12);
    let far = kerb_at(0.30);
    assert!((far.distance - 0.5).abs() < 1e-12, "{far:?}");
}

#[test]
fn a_steep_rim_contact_takes_up_its_load_smoothly_between_sixty_and_46_degrees() {
    use rollcage::{wheel_disc_load_share, WHEEL_DISC_FULL_NORMAL_COS, WHEEL_DISC_MIN_NORMAL_COS};
    assert_eq!(wheel_disc_load_share(WHEEL_DISC_MIN_NORMAL_COS), 0.0);
    assert_eq!(wheel_disc_load_share(WHEEL_DISC_FULL_NORMAL_COS), 1.0);
    assert_eq!(wheel_disc_load_share(1.0), 1.0);
    assert_eq!(wheel_disc_load_share(f64::NAN), 0.0);
    // Smoothstep: half at the middle, and no step anywhere (1e-3 apart in the cosine,
    // the share moves by at most 1.5 / 0.2 * 1e-3, the smoothstep's steepest slope).
    assert!((wheel_disc_load_share(0.6) - 0.5).abs() < 1e-12);
    let mut c = 0.45;
    while c < 0.75 {
        let d = wheel_disc_load_share(c + 1e-3) - wheel_disc_load_share(c);
        assert!((0.0..=7.5e-3 + 1e-12).contains(&d), "{c}: {d}");
        c += 1e-3;
    }
}

#[test]
fn a_disc_meets_the_top_crease_of_a_steep_heightfield_step_on_grids_and_fine_meshes() {
    // Heights 0 up to x = 0.2 m and 0.2 m from x = 0.25 m (a 76 degree facet between, too
    // steep for the rim: 60 degrees at most). The mount 0.5 m up at x = 0: the rim meets
    // the step's top crease (0.25, 0.2) when the centre is a radius from it, s = 0.3 + r
    // - sqrt(r^2 - 0.25^2) = 0.415 m down, before the road (0.5 m) or the lower crease
    // (0.568 m). The same as a mesh of 5 cm triangles, whose footprint spans more cells
    // than the mesh grid's query takes (the hierarchy's walk).
    let h = |x: f64| ((x - 0.2) / 0.05).clamp(0.0, 1.0) * 0.2;
    let hf = Heightfield::from_fn(41, 41, 0.05, [-1.0, -1.0], |x, _| h(x)).unwrap();
    let mesh = rollcage::TriangleMesh::from_heightfield(&hf).unwrap();
    let want = 0.3 + R - (R * R - 0.25f64 * 0.25).sqrt();
    for terrain in [Terrain::heightfield(hf), Terrain::mesh(mesh)] {
        let hit = terrain
            .disc_cast(Vec3::new(0.0, 0.0, 0.5), DOWN, FORWARD, R, 0.8)
            .unwrap();
        // Sample positions are multiples of 0.05 m, rounded: 1e-12.
        assert!(
            (hit.distance - want).abs() < 1e-12,
            "{} {}",
            hit.distance,
            want
        );
        assert!((hit.point - Vec3::new(0.25, 0.0, 0.2)).length() < 1e-12);
    }
}

#[test]
fn a_disc_given_a_tilted_rolling_direction_lies_in_the_plane_meant_and_none_is_a_ray() {
    // The kerb of `a_disc_meets_a_kerbs_edge_before_its_axis_reaches_it`: a rolling
    // direction tilted off the axis's normal, or scaled, gives the same touch; a
    // direction along the axis, or a radius of 0, the ray's.
    let mut kerb = Terrain::flat();
    kerb.add_primitive(
        Primitive::cuboid(
            Vec3::new(1.2, 0.0, 0.0),
            Vec3::new(1.0, 2.0, 0.1),
            Quat::IDENTITY,
            Surface::ASPHALT,
        )
        .unwrap(),
    );
    let mount = Vec3::new(0.0, 0.0, 0.5);
    let exact = kerb.disc_cast(mount, DOWN, FORWARD, R, 0.8).unwrap();
    let tilted = kerb
        .disc_cast(mount, DOWN, Vec3::new(2.0, 0.0, 0.7), R, 0.8)
        .unwrap();
    assert!((exact.distance - tilted.distance).abs() < 1e-12);
    assert!(
        exact.distance < 0.5 - 1e-3,
        "the kerb is met: {}",
        exact.distance
    );
    let ray = kerb.raycast(mount, DOWN, 0.8).unwrap();
    for hit in [
        kerb.disc_cast(mount, DOWN, DOWN, R, 0.8).unwrap(),
        kerb.disc_cast(mount, DOWN, FORWARD, 0.0, 0.8).unwrap(),
        kerb.disc_cast(mount, DOWN, FORWARD, f64::NAN, 0.8).unwrap(),
    ] {
        assert_eq!(hit.distance, ray.distance);
    }
}
