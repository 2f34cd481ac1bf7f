//! The report of which vehicles touched (`Batch::vehicle_contact_pairs`): its impulses
//! are the ones the steps applied (a car resting on another is held up by its weight, a
//! crash's impulses add up to the momentum the struck car gains, over one call of many
//! steps as over many calls of one), its approach speed and depth say how the cars met,
//! its points agree with each car's count, and it names the right vehicles through
//! removals, teleports and any thread count.

use std::sync::Arc;

use rollcage::batch::Batch;
use rollcage::{scenes, Terrain, Vec3, VehicleContactPair, VehicleId, VehicleModel, VehicleParams};

const DT: f64 = 1.0 / 240.0;

/// The pair's impulse on `id` (N s, world): `impulse_w` if it is `a`, the opposite if
/// `b`.
fn impulse_on(p: &VehicleContactPair, id: VehicleId) -> Vec3 {
    if p.a == id {
        p.impulse_w
    } else {
        assert_eq!(p.b, id, "{id:?} is not in {p:?}");
        -p.impulse_w
    }
}

#[test]
fn a_car_resting_on_another_is_held_up_by_a_reported_force_equal_to_its_weight() {
    // The sedan on a sedan's roof, 10 s to settle. At rest the pair's force is all that
    // holds the upper car against gravity: m g upwards, pushing it along +z, with the
    // four corners of its box's bottom on the roof, overlapping by the chassis springs'
    // sag, and nothing approaching.
    let params = VehicleParams::sedan();
    let scenes::Stack {
        batch: mut b,
        lower,
        upper,
    } = scenes::stack(&params, &params);
    let settle = (10.0 / DT) as u32;
    b.step(DT, settle).unwrap();
    let settled: Vec<_> = b.vehicle_contact_pairs().collect();
    // One step alone: the report of that step.
    b.step(DT, 1).unwrap();
    let pairs: Vec<_> = b.vehicle_contact_pairs().collect();
    assert_eq!(pairs.len(), 1, "{pairs:?}");
    let p = pairs[0];
    // `a` is the lower row: the car added first.
    assert_eq!((p.a, p.b, p.steps), (lower, upper, 1));
    // B dropped 0.3 m onto A's roof at the start and has rested there since: it touched
    // in all but the first steps of its fall, about 0.25 s at 1/240 s (60 steps).
    assert!(
        settled.len() == 1 && settled[0].steps > settle - 80 && settled[0].steps < settle,
        "{settled:?}"
    );
    let weight = params.mass * params.gravity_w.length();
    let f = impulse_on(&p, upper) * (1.0 / DT);
    // 0.1 %: at rest (speeds under 1e-9 m/s) the force balances the weight but for
    // the rounding of the spring's sag; the friction holds no weight on a level roof.
    assert!(
        (f.z / weight - 1.0).abs() < 1e-3 && f.x.hypot(f.y) < 1e-3 * weight,
        "the lower car pushes the upper one with {f:?} N; it weighs {weight} N"
    );
    let up = if p.a == upper { 1.0 } else { -1.0 };
    // 1e-3: the two bodies sit pitched by about a milliradian on their suspensions.
    assert!(
        (p.normal_w.z * up - 1.0).abs() < 1e-3,
        "normal {:?}",
        p.normal_w
    );
    assert_eq!(p.points, b.vehicle_contact_points_of(upper).unwrap());
    // The sag of four corners, each two chassis springs of m omega^2 / 4 in series:
    // 4 (m omega^2 / 8) x = m g, x = 2 g / omega^2 (2 cm at 5 Hz), the corners' mean
    // overlap. The report gives the deepest: the bodies sit pitched by about a
    // milliradian, so the corners 4.9 m apart differ by about 5 mm (measured: the
    // deepest 3.3 mm below the mean); -1 mm and +5 mm around the sag.
    let omega = 2.0 * std::f64::consts::PI * params.chassis_contact_frequency_hz;
    let sag = 8.0 * params.gravity_w.length() / (f64::from(p.points) * omega * omega);
    assert!(
        p.depth > sag - 1e-3 && p.depth < sag + 5e-3,
        "deepest overlap {} m, sag {sag} m",
        p.depth
    );
    // Resting: 1e-6 m/s is rounding (the cars move under 1e-9 m/s).
    assert!(
        p.approach_speed.abs() < 1e-6,
        "approach {}",
        p.approach_speed
    );
    // The points sit on the lower car's roof, around its middle: within the sag (and
    // the pitch's 2 mm at the middle) of the roof's height and 0.1 m of the box's centre along x and y
    // (the same box on top, aligned).
    let sl = b.state(lower).unwrap();
    let centre = sl.position_w + sl.rotation_wb.rotate(params.chassis.center_b);
    let roof = centre.z + params.chassis.half_extents.z;
    let off = p.point_w - centre;
    assert!(
        (p.point_w.z - roof).abs() < sag + 2e-3 && off.x.hypot(off.y) < 0.1,
        "contact at {:?}, roof at {roof} m, box centre {centre:?}",
        p.point_w
    );
}

#[test]
fn the_impulses_reported_for_a_crash_add_up_to_the_momentum_the_struck_car_gains() {
    // Two sedans without air drag 100 m above the ground, A at 20 m/s into B's back,
    // 0.5 m apart. Gravity pulls both alike along z, so along x only the pair's force
    // acts on B: the sum of the reported force times dt over the steps is B's
    // momentum along x. They close 8.3 cm a step, faster than the 1 m/s at which the
    // contact looks ahead, so the step they meet in is reported with a negative depth
    // (the gap it closed), at most a step's travel, and an approach of 20 m/s along x.
    let mut b = Batch::new(Arc::new(Terrain::flat()));
    let params = VehicleParams {
        drag_constant: 0.0,
        ..VehicleParams::sedan()
    };
    let m = b
        .add_model(VehicleModel::new(params.clone()).unwrap())
        .unwrap();
    let len = 2.0 * params.chassis.half_extents.x;
    let a = b.add_on_ground(m, 0.0, 0.0, 0.0, 100.0).unwrap();
    let c = b.add_on_ground(m, len + 0.5, 0.0, 0.0, 100.0).unwrap();
    let mut sa = b.state(a).unwrap();
    sa.velocity_w = Vec3::new(20.0, 0.0, 0.0);
    b.set_state(a, sa).unwrap();
    b.set_vehicle_contact(true);
    let start = b.snapshot();
    let mut impulse = Vec3::ZERO;
    let mut first: Option<VehicleContactPair> = None;
    let mut touched = 0;
    let steps = (0.5 / DT) as u32;
    for _ in 0..steps {
        b.step(DT, 1).unwrap();
        for p in b.vehicle_contact_pairs() {
            impulse += impulse_on(&p, c);
            touched += p.steps;
            first.get_or_insert(p);
        }
    }
    let first = first.expect("the cars never touched");
    // The same half second in one call: one entry for the pair, its impulse the same sum
    // in the same order (the same bits), its touch that of the step they met in (the
    // fastest closing), and they touched in the same steps.
    let after = b.state(c).unwrap();
    b.restore(&start).unwrap();
    b.step(DT, steps).unwrap();
    assert_eq!(
        b.state(c).unwrap(),
        after,
        "one call of {steps} steps or {steps} of one"
    );
    let whole: Vec<_> = b.vehicle_contact_pairs().collect();
    assert_eq!(whole.len(), 1, "{whole:?}");
    assert_eq!(
        (
            impulse_on(&whole[0], c),
            whole[0].steps,
            whole[0].approach_speed,
            whole[0].depth
        ),
        (impulse, touched, first.approach_speed, first.depth)
    );
    // And in single steps that keep adding to one report: the same entry.
    b.restore(&start).unwrap();
    b.clear_vehicle_contact_pairs();
    for _ in 0..steps {
        b.step_keeping_contact_report(DT, 1).unwrap();
    }
    assert_eq!(b.vehicle_contact_pairs().collect::<Vec<_>>(), whole);
    // Exact but for rounding: the speed is a sum of a few hundred steps' F dt / m.
    assert!(
        (first.approach_speed - 20.0).abs() < 1e-9,
        "they met closing at {} m/s",
        first.approach_speed
    );
    assert!(
        first.depth <= 0.0 && -first.depth <= 20.0 * DT,
        "met {} m deep",
        first.depth
    );
    // Face to face in line: the normal is the boxes' x axis, B pushing A back.
    let back = if first.a == a { -1.0 } else { 1.0 };
    assert!(
        (first.normal_w.x * back - 1.0).abs() < 1e-12,
        "normal {:?}",
        first.normal_w
    );
    let gained = after.velocity_w.x * params.mass;
    // 1e-9 of the 3e4 N s exchanged: rounding of the sums.
    assert!(
        (impulse.x - gained).abs() < 1e-9 * gained.abs(),
        "reported {} N s, B gained {gained} kg m/s",
        impulse.x
    );
    assert!(
        gained > 0.4 * 20.0 * params.mass,
        "B gained only {gained} kg m/s"
    );
}

/// 48 sedans parked in rows 1.5 m apart side to side (their boxes 1.84 m wide
/// overlap), on flat ground, with contact on, stepped 20 times on `threads` threads.
fn parked_crowd(threads: usize) -> (Batch, Vec<VehicleId>) {
    let mut b = Batch::new(Arc::new(Terrain::flat()));
    b.set_threads(threads).unwrap();
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let ids = (0..48)
        .map(|i| {
            let (x, y) = ((i / 8) as f64 * 6.0, (i % 8) as f64 * 1.5);
            b.add_on_ground(m, x, y, 0.0, 0.0).unwrap()
        })
        .collect();
    b.set_vehicle_contact(true);
    b.step(DT, 19).unwrap();
    // The last step alone, so the report's points are those of the cars' last step.
    b.step(DT, 1).unwrap();
    (b, ids)
}

#[test]
fn the_pairs_are_the_same_on_any_thread_count_and_add_up_to_each_cars_points() {
    let (one, ids) = parked_crowd(1);
    let (two, _) = parked_crowd(2);
    let pairs: Vec<_> = one.vehicle_contact_pairs().collect();
    // Six rows of eight, each car overlapping its neighbours in the row: 7 pairs a row.
    assert_eq!(pairs.len(), 6 * 7, "{pairs:?}");
    assert_eq!(
        format!("{pairs:?}"),
        format!("{:?}", two.vehicle_contact_pairs().collect::<Vec<_>>()),
        "the report differs between 1 and 2 threads"
    );
    for &id in &ids {
        let summed: u32 = pairs
            .iter()
            .filter(|p| p.a == id || p.b == id)
            .map(|p| p.points)
            .sum();
        assert_eq!(summed, one.vehicle_contact_points_of(id).unwrap(), "{id:?}");
    }
}

#[test]
fn the_pairs_follow_removals_and_drop_a_car_whose_state_is_set() {
    let (mut b, ids) = parked_crowd(1);
    let before: Vec<_> = b.vehicle_contact_pairs().collect();
    // Car 0 (row 0: the last row moves into it) and car 9 (its pairs go with it).
    b.remove(ids[0]).unwrap();
    b.remove(ids[9]).unwrap();
    let after: Vec<_> = b.vehicle_contact_pairs().collect();
    let kept: Vec<_> = before
        .iter()
        .copied()
        .filter(|p| ![p.a, p.b].iter().any(|&v| v == ids[0] || v == ids[9]))
        .collect();
    // The moved car's pairs may now have it as `a` (the lower row): the same pairs, each
    // put with its lower id first and the impulse and normal turned to suit.
    let by_id = |pairs: &[VehicleContactPair]| {
        let mut v: Vec<_> = pairs
            .iter()
            .map(|&p| {
                if p.a < p.b {
                    p
                } else {
                    VehicleContactPair {
                        a: p.b,
                        b: p.a,
                        impulse_w: -p.impulse_w,
                        normal_w: -p.normal_w,
                        ..p
                    }
                }
            })
            .collect();
        v.sort_by_key(|p| (p.a, p.b));
        v
    };
    assert_eq!(by_id(&after), by_id(&kept), "the pairs after the removals");
    assert!(
        after
            .windows(2)
            .all(|w| b.row(w[0].a).unwrap() < b.row(w[1].a).unwrap()
                || (w[0].a == w[1].a && b.row(w[0].b).unwrap() < b.row(w[1].b).unwrap())),
        "sorted by rows"
    );
    assert!(
        after
            .iter()
            .all(|p| b.row(p.a).unwrap() < b.row(p.b).unwrap()),
        "a before b"
    );
    assert_eq!(
        after.len(),
        before.len() - 3,
        "car 0 had one pair, car 9 two"
    );
    // Teleported away: it touched nothing at its new place.
    let moved = ids[20];
    let mut s = b.state(moved).unwrap();
    s.position_w.x += 100.0;
    b.set_state(moved, s).unwrap();
    assert!(b
        .vehicle_contact_pairs()
        .all(|p| p.a != moved && p.b != moved));
    assert_eq!(b.vehicle_contact_pairs().count(), after.len() - 2);
    b.set_vehicle_contact(false);
    assert_eq!(b.vehicle_contact_pairs().count(), 0);
}
