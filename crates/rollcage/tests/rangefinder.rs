//! Rangefinders: rays fixed to a car's body read the distance to the first ground or
//! primitive along them, exactly where geometry puts it, and a long ray walked cell by
//! cell reads what the wheels' cast over its whole bounding box reads.

mod common;
use common::*;
use std::sync::Arc;

use rollcage::rangefinder::{first_hit, MAX_RANGE};
use rollcage::{
    scenes, Batch, BatchError, Heightfield, Primitive, Quat, Rangefinder, RangefinderError,
    Surface, Terrain, Vec3, VehicleModel, VehicleParams,
};

/// Reads `rays` on one parked sedan through a `Vehicle` and through a `Batch` (checking
/// the two agree bit for bit) and returns the readings.
fn readings(
    terrain: &Terrain,
    car: &rollcage::Vehicle,
    rays: &[Rangefinder],
    range: f64,
) -> Vec<f64> {
    let mut single = vec![0.0; rays.len()];
    car.rangefinders(terrain, rays, range, &mut single).unwrap();
    let mut b = Batch::new(Arc::new(terrain.clone()));
    let m = b.add_model(car.model().clone()).unwrap();
    b.add(m, car.state).unwrap();
    let mut batch = vec![0.0; rays.len()];
    b.rangefinders(rays, range, &mut batch).unwrap();
    assert_eq!(
        single.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
        batch.iter().map(|d| d.to_bits()).collect::<Vec<_>>()
    );
    single
}

#[test]
fn a_ray_down_at_an_angle_meets_flat_ground_at_its_height_over_the_sine() {
    let flat = Terrain::flat();
    let car = settled(VehicleParams::sedan(), &flat, 3.0, -2.0, 0.7, 2.0);
    let rays: Vec<Rangefinder> = [0.05, 0.2, 0.6, 1.5]
        .iter()
        .map(|&a: &f64| {
            Rangefinder::new(Vec3::new(2.0, 0.5, 0.3), Vec3::new(a.cos(), 0.0, -a.sin()))
        })
        .collect();
    let got = readings(&flat, &car, &rays, 200.0);
    for (r, d) in rays.iter().zip(got) {
        // The ray in the world: from the body point, along the body direction turned.
        let q = car.state.rotation_wb;
        let o = car.state.position_w + q.rotate(r.origin_b);
        let u = q.rotate(r.direction_b * (1.0 / r.direction_b.length()));
        let expected = o.z / -u.z;
        // 1e-9 m: one division either way, the cast's own rounding.
        assert!((d - expected).abs() < 1e-9, "read {d}, expected {expected}");
    }
}

#[test]
fn a_long_ray_over_a_heightfield_reads_what_the_wheels_cast_reads() {
    // The hills' 2 m cells: rays up to 300 m long, shallow and steep, walked cell by
    // cell along the ray, against the cast the wheels use, which tests every cell of the
    // segment's bounding box. Some start outside the grid (which ends at +-256 m), some
    // run along its axes or straight down (the walk's one-axis and no-axis cases).
    let hills = scenes::bench_hills();
    let mut rng = Rng(0x5eed_1234);
    let (mut hits, mut misses) = (0, 0);
    for k in 0..3000 {
        let o = Vec3::new(
            rng.range(-300.0, 300.0),
            rng.range(-300.0, 300.0),
            rng.range(0.5, 6.0),
        );
        let (yaw, dip) = match k % 10 {
            0 => (
                (k % 4) as f64 * std::f64::consts::FRAC_PI_2,
                rng.range(-0.6, 0.1),
            ),
            1 => (0.0, -std::f64::consts::FRAC_PI_2),
            _ => (rng.range(-3.2, 3.2), rng.range(-0.6, 0.1)),
        };
        let u = Vec3::new(yaw.cos() * dip.cos(), yaw.sin() * dip.cos(), dip.sin());
        let range = rng.range(1.0, 300.0);
        let walked = first_hit(&hills, o, u, range).map(|h| (h.distance, h.normal));
        let whole = hills.raycast(o, u, range).map(|h| (h.distance, h.normal));
        match (walked, whole) {
            // 1e-9: the same facet's arithmetic; only a ray within rounding of a cell
            // corner could be taken by a neighbouring cell's facet.
            (Some((a, na)), Some((b, nb))) => {
                assert!((a - b).abs() < 1e-9, "{o:?} {u:?}: {a} vs {b}");
                assert!((na - nb).length() < 1e-9, "{o:?} {u:?}: {na:?} vs {nb:?}");
                hits += 1;
            }
            (None, None) => misses += 1,
            other => panic!("{o:?} {u:?} {range}: {other:?}"),
        }
    }
    assert!(hits > 800 && misses > 300, "{hits} hits, {misses} misses");
}

#[test]
fn a_ray_over_a_heightfield_of_a_tilted_plane_meets_the_plane_where_geometry_says() {
    // z = 0.1 x - 0.05 y sampled on 1 m cells: every facet is exactly the plane.
    let hf =
        Heightfield::from_fn(201, 201, 1.0, [-100.0, -100.0], |x, y| 0.1 * x - 0.05 * y).unwrap();
    let t = Terrain::heightfield(hf);
    let o = Vec3::new(-90.0, 80.0, 10.0);
    let u = Vec3::new(1.0, -0.5, -0.02);
    let u = u * (1.0 / u.length());
    // o + s u on the plane: o.z + s u.z = 0.1 (o.x + s u.x) - 0.05 (o.y + s u.y).
    let s = (0.1 * o.x - 0.05 * o.y - o.z) / (u.z - 0.1 * u.x + 0.05 * u.y);
    let d = first_hit(&t, o, u, 500.0).unwrap().distance;
    // 1e-9 relative: the plane's samples and the cast's arithmetic round.
    assert!((d - s).abs() < 1e-9 * s, "{d} vs {s}");
    assert!(s > 60.0, "a long ray: {s} m");
}

#[test]
fn a_ray_meets_a_box_ahead_at_its_face_and_nothing_past_its_range_or_pointing_up() {
    let wall = Primitive::cuboid(
        Vec3::new(30.0, 0.0, 1.0),
        Vec3::new(0.5, 5.0, 1.0),
        Quat::IDENTITY,
        Surface::ASPHALT,
    )
    .unwrap();
    let t = Terrain::flat().with_primitive(wall);
    let car = settled(VehicleParams::sedan(), &t, 0.0, 0.0, 0.0, 2.0);
    let ahead = Rangefinder::new(Vec3::new(2.5, 0.0, 0.0), Vec3::X);
    let up = Rangefinder::new(Vec3::ZERO, Vec3::new(0.3, 0.0, 1.0));
    let [d, sky] = readings(&t, &car, &[ahead, up], 100.0)[..] else {
        unreachable!()
    };
    let o = car.state.position_w + car.state.rotation_wb.rotate(ahead.origin_b);
    let u = car.state.rotation_wb.rotate(Vec3::X);
    // The face at x = 29.5 m, along the (almost level) forward axis: 1e-9 m.
    assert!((d - (29.5 - o.x) / u.x).abs() < 1e-9, "{d}");
    assert_eq!(sky, f64::INFINITY);
    // A range short of the wall reads nothing.
    assert_eq!(readings(&t, &car, &[ahead], 20.0), [f64::INFINITY]);
}

#[test]
fn a_ray_from_inside_the_ground_reads_zero() {
    let flat = Terrain::flat();
    let car = settled(VehicleParams::sedan(), &flat, 0.0, 0.0, 0.0, 2.0);
    let below = Rangefinder::new(Vec3::new(0.0, 0.0, -5.0), Vec3::X);
    assert_eq!(readings(&flat, &car, &[below], 10.0), [0.0]);
}

#[test]
fn bad_rangefinders_are_refused_by_index_before_anything_is_written() {
    let flat = Terrain::flat();
    let car = settled(VehicleParams::sedan(), &flat, 0.0, 0.0, 0.0, 0.5);
    let mut b = Batch::new(Arc::new(flat.clone()));
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    b.add(m, car.state).unwrap();
    let good = Rangefinder::new(Vec3::ZERO, Vec3::X);
    let nan = f64::NAN;
    let cases: [(Vec<Rangefinder>, f64, RangefinderError); 7] = [
        (
            vec![good, Rangefinder::new(Vec3::new(nan, 0.0, 0.0), Vec3::X)],
            10.0,
            RangefinderError::BadOrigin { index: 1 },
        ),
        (
            vec![Rangefinder::new(Vec3::ZERO, Vec3::ZERO)],
            10.0,
            RangefinderError::BadDirection { index: 0 },
        ),
        (
            vec![
                good,
                Rangefinder::new(Vec3::ZERO, Vec3::new(0.0, f64::INFINITY, 0.0)),
            ],
            10.0,
            RangefinderError::BadDirection { index: 1 },
        ),
        (vec![good], 0.0, RangefinderError::BadRange(0.0)),
        (vec![good], -1.0, RangefinderError::BadRange(-1.0)),
        (
            vec![good],
            2.0 * MAX_RANGE,
            RangefinderError::BadRange(2.0 * MAX_RANGE),
        ),
        (
            vec![good],
            f64::INFINITY,
            RangefinderError::BadRange(f64::INFINITY),
        ),
    ];
    for (rays, range, want) in cases {
        let mut out = vec![7.0; rays.len()];
        assert_eq!(
            car.rangefinders(&flat, &rays, range, &mut out),
            Err(want.clone())
        );
        assert_eq!(
            b.rangefinders(&rays, range, &mut out),
            Err(BatchError::Rangefinder(want))
        );
        assert!(out.iter().all(|&v| v == 7.0), "written: {out:?}");
    }
    let mut short = vec![7.0; 1];
    assert_eq!(
        b.rangefinders(&[good, good], 10.0, &mut short),
        Err(BatchError::WrongLength {
            expected: 2,
            got: 1
        })
    );
    assert_eq!(
        car.rangefinders(&flat, &[good, good], 10.0, &mut short),
        Err(RangefinderError::WrongLength {
            expected: 2,
            got: 1
        })
    );
}

#[test]
fn rangefinders_read_on_threads_give_the_same_bits_as_on_one() {
    // 600 cars on the hills (past the 512 rows from which a read is shared), nine rays
    // each, read on one thread and on two.
    let mut b = bench_fleet(600);
    let rays = fan(-0.6, 0.15, Vec3::new(2.4, 0.0, 0.0), -0.15);
    let mut one = vec![0.0; 600 * 9];
    b.rangefinders(&rays, 40.0, &mut one).unwrap();
    let mut two = vec![0.0; 600 * 9];
    b.set_threads(2).unwrap();
    b.rangefinders_on_threads(&rays, 40.0, &mut two).unwrap();
    let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
    assert!(
        one.iter().filter(|d| d.is_finite()).count() > 600 * 9 / 2,
        "most rays see the hills"
    );
    assert_eq!(
        b.rangefinders_on_threads(&rays, -1.0, &mut two),
        Err(BatchError::Rangefinder(RangefinderError::BadRange(-1.0)))
    );
}

/// Two sedans parked on flat ground: `a` at the origin facing +x, `b` with its centre
/// of mass at (x, y) turned by `yaw`. Returns the batch and `b`'s chassis box (centre,
/// half extents) in the world.
fn two_cars(x: f64, y: f64, yaw: f64) -> (Batch, Vec3, Vec3) {
    let mut b = Batch::new(Arc::new(Terrain::flat()));
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    b.add_on_ground(m, 0.0, 0.0, 0.0, 0.0).unwrap();
    b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
    b.step(1.0 / 240.0, 480).unwrap();
    let s = b.state_at(1);
    let p = VehicleParams::sedan();
    let centre = s.position_w + s.rotation_wb.rotate(p.chassis.center_b);
    (b, centre, p.chassis.half_extents)
}

#[test]
fn a_ray_seeing_vehicles_meets_the_car_ahead_at_its_rear_face_and_its_side_when_turned() {
    // Level rays forward from car a's centre of mass: they run over flat ground and meet
    // nothing unless they see car b, 15 m ahead, at its rear face (centre less half its
    // length) or, turned a quarter round, at its side (centre less half its width).
    let ahead = [Rangefinder::new(Vec3::ZERO, Vec3::X)];
    for (yaw, half) in [(0.0, 0), (std::f64::consts::FRAC_PI_2, 1)] {
        let (mut b, centre, h) = two_cars(15.0, 0.0, yaw);
        let mut plain = [0.0; 2];
        b.rangefinders(&ahead, 50.0, &mut plain).unwrap();
        assert_eq!(
            plain[0],
            f64::INFINITY,
            "no vehicles: over flat ground, nothing"
        );
        let mut seen = [0.0; 2];
        b.rangefinders_seeing_vehicles(&ahead, 50.0, &mut seen)
            .unwrap();
        // Where a's ray starts and points: from its centre of mass along its body x.
        let s = b.state_at(0);
        let u = s.rotation_wb.rotate(Vec3::X);
        let face = centre.x - [h.x, h.y][half];
        let expected = (face - s.position_w.x) / u.x;
        // 1 mm: the parked bodies sit within a milliradian of level and of their yaw.
        assert!(
            (seen[0] - expected).abs() < 1e-3,
            "yaw {yaw}: {} vs {expected}",
            seen[0]
        );
        // Car b's own forward ray (starting inside its own box) reads what it reads
        // without vehicles: its own box is not seen, and a is behind or beside it.
        assert_eq!(seen[1], plain[1], "yaw {yaw}");
    }
}

#[test]
fn a_car_beside_the_ray_or_beyond_its_range_is_not_seen() {
    // Car b 15 m ahead but 3 m to the side (the sedan is 1.84 m wide), or 60 m ahead
    // with a 50 m range.
    let ahead = [Rangefinder::new(Vec3::ZERO, Vec3::X)];
    for (x, y) in [(15.0, 3.0), (60.0, 0.0)] {
        let (mut b, _, _) = two_cars(x, y, 0.0);
        let mut seen = [0.0; 2];
        b.rangefinders_seeing_vehicles(&ahead, 50.0, &mut seen)
            .unwrap();
        assert_eq!(seen[0], f64::INFINITY, "b at ({x}, {y})");
    }
}

#[test]
fn rangefinders_seeing_vehicles_give_the_same_bits_on_two_threads_as_on_one() {
    // 600 cars of the bench fleet (some 20 m apart), nine rays each, 60 m long: many see
    // another car.
    let mut b = bench_fleet(600);
    let rays = fan(-0.8, 0.2, Vec3::new(2.4, 0.0, 0.2), 0.0);
    let (mut ground, mut one, mut two) = (vec![0.0; 5400], vec![0.0; 5400], vec![0.0; 5400]);
    b.rangefinders(&rays, 60.0, &mut ground).unwrap();
    b.rangefinders_seeing_vehicles(&rays, 60.0, &mut one)
        .unwrap();
    b.set_threads(2).unwrap();
    b.rangefinders_seeing_vehicles(&rays, 60.0, &mut two)
        .unwrap();
    let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
    // Seeing cars only shortens readings, and does for some rays.
    assert!(one.iter().zip(&ground).all(|(v, g)| v <= g));
    let nearer = one.iter().zip(&ground).filter(|(v, g)| v < g).count();
    assert!(nearer > 20, "{nearer} rays saw a car");
}

/// `n` sedans of the benchmark's fleet on its hills, settled for a quarter second.
fn bench_fleet(n: usize) -> Batch {
    let mut b = Batch::new(Arc::new(scenes::bench_hills()));
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
    }
    b.step(1.0 / 240.0, 60).unwrap();
    b
}

/// Nine rays from `origin_b` (body frame), at yaws `first + k step` (rad), rising `dz` per
/// unit of horizontal run (negative: down).
fn fan(first: f64, step: f64, origin_b: Vec3, dz: f64) -> Vec<Rangefinder> {
    (0..9)
        .map(|k| {
            let yaw = first + step * k as f64;
            Rangefinder::new(origin_b, Vec3::new(yaw.cos(), yaw.sin(), dz))
        })
        .collect()
}
