//! Contact between the vehicles of a batch: pair forces are equal and opposite (momentum
//! is kept), an impact is between perfectly inelastic and elastic, random collisions
//! never add energy, cars placed overlapping part no faster than the push-out bound,
//! cars do not pass through each other, a car rests on another's roof with its weight on
//! the lower car's wheels and without rocking at 1/60 s, and results do not depend on the thread count (also with the pairs shared
//! between threads, and with cars added, removed, reset or teleported between steps),
//! on a restore, or (for cars that never meet) on whether contact is on at all.

use std::sync::Arc;

mod common;
use common::Rng;
use rollcage::batch::Batch;
use rollcage::{scenes, Controls, Quat, Terrain, Vec3, VehicleModel, VehicleParams, VehicleState};

const DT: f64 = 1.0 / 240.0;

fn bits(s: &VehicleState) -> String {
    format!("{s:?}")
}

/// A sedan without air drag, so in the air only gravity and the other car act on it.
fn sedan_in_vacuum() -> VehicleModel {
    VehicleModel::new(VehicleParams {
        drag_constant: 0.0,
        ..VehicleParams::sedan()
    })
    .unwrap()
}

/// Length, width and height of the sedan's chassis box (m).
fn box_size(m: &VehicleModel) -> Vec3 {
    m.params().chassis.half_extents * 2.0
}

#[test]
fn a_head_on_impact_in_the_air_keeps_momentum_and_is_between_inelastic_and_elastic() {
    // Two equal cars 100 m above flat ground, A at 3 m/s into B at rest, boxes in line.
    // Gravity acts on both alike, so along x only the pair's own forces act: momentum
    // m (vA + vB) stays 3m to rounding. For equal masses a restitution e in [0, 1]
    // leaves vA' = 1.5 (1 - e) in [0, 1.5] and vB' = 1.5 (1 + e) in [1.5, 3].
    let terrain = Arc::new(Terrain::flat());
    let mut b = Batch::new(terrain);
    let model = b.add_model(sedan_in_vacuum()).unwrap();
    let len = box_size(&b.models()[0]).x;
    let a = b.add_on_ground(model, 0.0, 0.0, 0.0, 100.0).unwrap();
    let c = b.add_on_ground(model, len + 0.05, 0.0, 0.0, 100.0).unwrap();
    let mut sa = b.state(a).unwrap();
    sa.velocity_w = Vec3::new(3.0, 0.0, 0.0);
    b.set_state(a, sa).unwrap();
    b.set_vehicle_contact(true);
    let mut touched = false;
    let mut points = [0u32; 2];
    for _ in 0..(0.5 / DT) as usize {
        b.step(DT, 1).unwrap();
        b.vehicle_contact_points(&mut points).unwrap();
        touched |= points[0] > 0;
        assert_eq!(
            points[0], points[1],
            "a contact point is counted for both cars"
        );
    }
    assert!(touched, "the cars never touched");
    let (va, vb) = (
        b.state(a).unwrap().velocity_w,
        b.state(c).unwrap().velocity_w,
    );
    // Rounding of a few hundred steps of forces of some 1e5 N on 1e3 kg.
    assert!(
        (va.x + vb.x - 3.0).abs() < 1e-9,
        "momentum / m went from 3 to {}",
        va.x + vb.x
    );
    // Sideways and vertically too (the pitch the impact gives them slides the faces
    // against each other, and friction acts on both alike): gravity alone changes the
    // sum, by 2 g t.
    let g = b.models()[0].params().gravity_w.z;
    let t = b.state(a).unwrap().time;
    assert!((va.y + vb.y).abs() < 1e-9, "sideways {va:?} {vb:?}");
    assert!(
        (va.z + vb.z - 2.0 * g * t).abs() < 1e-9,
        "vertical {va:?} {vb:?}"
    );
    assert_eq!(points, [0, 0], "still touching after 0.5 s: {va:?} {vb:?}");
    // 1e-6 m/s: the bounds are exact, the velocities carry rounding.
    assert!(
        (-1e-6..=1.5 + 1e-6).contains(&va.x) && (1.5 - 1e-6..=3.0 + 1e-6).contains(&vb.x),
        "vA' = {} and vB' = {} outside restitution in [0, 1]",
        va.x,
        vb.x
    );
}

#[test]
fn cars_placed_overlapping_are_pushed_apart_no_faster_than_the_push_out_bound() {
    // Two equal cars 100 m above flat ground, at rest, B placed 1 m into A along x: past
    // the springs' working depth, so the full spring pushes them apart. The pair's
    // normal force may not separate a point faster than 2 m/s by a step's end
    // (`MAX_PUSH_SPEED` in vehicle_contact.rs), so they part at no more than that, and
    // momentum stays 0. Gravity acts on both alike.
    for overlap in [0.3, 1.0, 2.0] {
        let mut b = Batch::new(Arc::new(Terrain::flat()));
        let model = b.add_model(sedan_in_vacuum()).unwrap();
        let len = box_size(&b.models()[0]).x;
        let a = b.add_on_ground(model, 0.0, 0.0, 0.0, 100.0).unwrap();
        let c = b
            .add_on_ground(model, len - overlap, 0.0, 0.0, 100.0)
            .unwrap();
        b.set_vehicle_contact(true);
        b.step(DT, (2.0 / DT) as u32).unwrap();
        let (va, vb) = (
            b.state(a).unwrap().velocity_w,
            b.state(c).unwrap().velocity_w,
        );
        assert!(
            va.x.abs() < 1e-9 || (va.x + vb.x).abs() < 1e-9,
            "momentum {va:?} {vb:?}"
        );
        // 5 %: the bound is kept per point, on the pair's mass at that point with the
        // force shared by the points, and the centres also carry the pitch the push
        // gives the bodies (measured 2.07 m/s; the explicit dampers gave 2.25-2.30 and
        // the implicit ones without the bound 2.60).
        let parting = vb.x - va.x;
        assert!(
            parting <= 2.0 * 1.05,
            "{overlap} m overlap: the cars part at {parting} m/s"
        );
        assert!(parting > 0.0, "{overlap} m overlap: not pushed apart");
    }
}

#[test]
fn cars_colliding_in_the_air_never_gain_energy_and_keep_their_momentum() {
    // 24 sedans without drag thrown at each other 500 m up, at random attitudes, speeds
    // up to 6 m/s and spins up to 2 rad/s, 2 s, within a 16 m cube: only gravity and the
    // pairs act. The pair springs store and give back, the dampers and friction take,
    // the push-out bound only lowers a force, and semi-implicit Euler under gravity
    // alone loses m g^2 dt^2 / 2 a step, so the total kinetic and potential energy at any
    // step where no pair touches is at most where it started, and the momentum changes
    // by gravity alone.
    for (seed, dt) in [(1u64, 1.0 / 60.0), (2, 1.0 / 120.0), (3, 1.0 / 240.0)] {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ seed);
        let mut b = Batch::new(Arc::new(Terrain::flat()));
        let model = b.add_model(sedan_in_vacuum()).unwrap();
        let (mass, inertia) = (
            b.models()[0].params().mass,
            b.models()[0].params().inertia_b,
        );
        let g = b.models()[0].params().gravity_w;
        let mut ids = Vec::new();
        while ids.len() < 24 {
            let id = b.add_on_ground(model, 0.0, 0.0, 0.0, 0.0).unwrap();
            let mut s = b.state(id).unwrap();
            s.position_w = Vec3::new(
                rng.range(-8.0, 8.0),
                rng.range(-8.0, 8.0),
                rng.range(492.0, 508.0),
            );
            s.rotation_wb = Quat::from_yaw_pitch_roll(
                rng.range(-3.1, 3.1),
                rng.range(-1.5, 1.5),
                rng.range(-3.1, 3.1),
            );
            s.velocity_w = Vec3::new(
                rng.range(-6.0, 6.0),
                rng.range(-6.0, 6.0),
                rng.range(-6.0, 6.0),
            );
            s.angular_velocity_w = Vec3::new(
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
            );
            b.set_state(id, s).unwrap();
            ids.push(id);
        }
        b.set_vehicle_contact(true);
        let t0 = b.state(ids[0]).unwrap().time;
        let totals = |b: &Batch| {
            let (mut e, mut p) = (0.0, Vec3::ZERO);
            for &id in &ids {
                let s = b.state(id).unwrap();
                let w = s.angular_velocity_w;
                let i_w = inertia.rotated_by(&s.rotation_wb.to_mat3());
                e += 0.5 * mass * s.velocity_w.length_squared() + 0.5 * w.dot(i_w.mul_vec(w))
                    - mass * g.dot(s.position_w);
                p += s.velocity_w * mass;
            }
            (e, p)
        };
        let (_, p0) = totals(&b);
        // Random placements overlap; let any such pair part before the energy is taken,
        // and count only the steps that touch after it.
        let mut points = vec![0u32; ids.len()];
        let mut e0 = None;
        let (mut met, mut checked) = (0, 0);
        for _ in 0..(2.0 / dt) as u32 {
            b.step(dt, 1).unwrap();
            b.vehicle_contact_points(&mut points).unwrap();
            let touching = points.iter().any(|&n| n > 0);
            met += (touching && e0.is_some()) as u32;
            if touching {
                continue;
            }
            let (e, _) = totals(&b);
            match e0 {
                None => e0 = Some(e),
                Some(e0) => {
                    checked += 1;
                    // 1e-9 of the fleet's weight times 1 m: rounding of sums of 1e7 J.
                    let tol = 1e-9 * 24.0 * mass * g.length();
                    assert!(e <= e0 + tol, "dt {dt}: energy rose by {} J", e - e0);
                }
            }
        }
        assert!(
            met > 0 && checked > 0,
            "dt {dt}: touched {met} steps, checked {checked}"
        );
        // Momentum: each pair's forces are equal and opposite, so only gravity changes it
        // (1e-6 kg m/s: rounding of sums of 1e5 kg m/s over hundreds of steps).
        let (_, p) = totals(&b);
        let t = b.state(ids[0]).unwrap().time;
        let want = p0 + g * (24.0 * mass * (t - t0));
        assert!(
            (p - want).length() < 1e-6,
            "dt {dt}: momentum {p:?}, want {want:?}"
        );
    }
}

#[test]
fn a_car_driven_into_a_parked_car_does_not_pass_through_it() {
    // A at full throttle from 3 m behind B, which stands with its handbrake on, for
    // 6 s. Their boxes, in line on flat ground, must never overlap by more than the
    // contact spring's working depth (0.1 m) plus what the stop allows in a step.
    let terrain = Arc::new(Terrain::flat());
    let mut b = Batch::new(terrain);
    let model = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let len = box_size(&b.models()[0]).x;
    let a = b.add_on_ground(model, 0.0, 0.0, 0.0, 0.0).unwrap();
    let c = b.add_on_ground(model, len + 3.0, 0.0, 0.0, 0.0).unwrap();
    b.set_controls(a, Controls::throttle(1.0)).unwrap();
    b.set_controls(
        c,
        Controls {
            handbrake: 1.0,
            ..Controls::default()
        },
    )
    .unwrap();
    b.set_vehicle_contact(true);
    let mut closest = f64::INFINITY;
    for _ in 0..(6.0 / DT) as usize {
        b.step(DT, 1).unwrap();
        let (pa, pc) = (
            b.state(a).unwrap().position_w,
            b.state(c).unwrap().position_w,
        );
        closest = closest.min(pc.x - pa.x);
    }
    let (sa, sc) = (b.state(a).unwrap(), b.state(c).unwrap());
    assert!(
        closest > len - 0.15,
        "centres came within {closest} m of each other; the boxes are {len} m long"
    );
    // A pushes B: its drive force exceeds B's locked rear wheels' sliding friction.
    assert!(
        sc.position_w.x > len + 3.0 + 0.5,
        "B was not pushed: {:?}",
        sc.position_w
    );
    for s in [&sa, &sc] {
        assert!(s.is_finite() && s.up_w().z > 0.95, "not upright: {s:?}");
    }
}

#[test]
fn cars_crashing_at_speed_at_large_steps_meet_where_they_touch_and_stop_their_approach_within_a_step(
) {
    // A sedan at `v` m/s into a parked one, from behind (boxes in line) or into its
    // side, on flat ground at step `dt`, from ten starting distances a tenth of a step's
    // travel apart (so they would meet at ten depths within a step). The step in which
    // they would meet stops only the approach that would carry them past touching
    // (speculative contact), so it ends with the boxes touching; the next stops the
    // rest, and an inelastic impact of equal masses leaves both at v / 2, parting at no
    // more than the 2 m/s push-out bound. Before the speculative contact they met up to
    // a step's travel deep, and at 1/30 s a car driven into a side at 45-60 m/s ended
    // tangled in it or beyond its middle (4 of those 20 crashes); shared point by point,
    // the stops took out only part of the approach a step (at 60 m/s they still closed
    // at 25 m/s after it), and at 1/60 s 15 of 60 crashes came out on the far side.
    let mut cases = vec![(30.0, true, 1.0 / 240.0)];
    for v in [30.0, 45.0, 60.0] {
        cases.extend([(v, false, 1.0 / 60.0), (v, true, 1.0 / 60.0)]);
    }
    for v in [45.0, 60.0] {
        cases.extend([(v, false, 1.0 / 30.0), (v, true, 1.0 / 30.0)]);
    }
    for (v, side, dt, phase) in cases
        .into_iter()
        .flat_map(|(v, side, dt)| (0..10).map(move |k| (v, side, dt, (k as f64 + 0.5) / 10.0)))
    {
        let scenes::Crash {
            batch: mut b,
            moving: a,
            parked: c,
            dir,
            touch,
        } = scenes::crash(side, v, phase * v * dt);
        let at = format!("{v} m/s, side {side}, dt 1/{:.0}, phase {phase}", 1.0 / dt);
        let mut points = [0u32; 2];
        let mut steps_in_contact = 0;
        let mut closest = f64::INFINITY;
        for _ in 0..(2.0 / dt) as usize {
            b.step(dt, 1).unwrap();
            let (sa, sc) = (b.state(a).unwrap(), b.state(c).unwrap());
            let gap = (sc.position_w - sa.position_w).dot(dir);
            closest = closest.min(gap);
            b.vehicle_contact_points(&mut points).unwrap();
            if points[0] == 0 && steps_in_contact == 0 {
                continue;
            }
            steps_in_contact += 1;
            if steps_in_contact == 1 {
                // The boxes' centres are `touch` apart along the path when they touch:
                // within 5 mm of it (the points' gaps are closed along the normal, the
                // body turning a little as it takes the stop).
                assert!(
                    (gap - touch).abs() < 5e-3,
                    "{at}: the step they met in ended {:.3} m from touching",
                    gap - touch
                );
            } else if steps_in_contact == 2 {
                // The joint stops' 8 sweeps of projected Gauss-Seidel leave up to
                // 0.7 % of the approach (0.31 m/s of 45 into a side at 1/30 s).
                let closing = (sa.velocity_w - sc.velocity_w).dot(dir);
                assert!(
                    closing < 0.01 * v && closing > -2.0 - 1e-6,
                    "{at}: after the second step in contact they close at {closing:.2} m/s"
                );
            }
        }
        assert!(steps_in_contact >= 2, "{at}: the cars never touched");
        // After, A pushes B along (B's tyres resist sliding, A's wheels roll), the
        // boxes sinking into each other only as deep as the pair's springs need to
        // hold that push: 5 cm, half their working depth.
        assert!(
            closest > touch - 0.05,
            "{at}: the centres came within {closest:.3} m along the path (touching: {touch:.3} m)"
        );
    }
}

/// `upper` dropped 0.3 m onto `lower`'s roof on flat ground with vehicle contact on,
/// 20 s at step `dt` to settle, then 20 s watched: the top car's largest speed (m/s),
/// largest angular speed (rad/s) and largest drift on the lower car (m).
fn stacked_rest(lower: &VehicleParams, upper: &VehicleParams, dt: f64) -> (f64, f64, f64) {
    let scenes::Stack {
        batch: mut b,
        lower: a,
        upper: top,
    } = scenes::stack(lower, upper);
    b.step(dt, (20.0 / dt) as u32).unwrap();
    let rel = |b: &Batch| b.state(top).unwrap().position_w - b.state(a).unwrap().position_w;
    let start = rel(&b);
    let (mut v_max, mut w_max, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..(20.0 / dt) as u32 {
        b.step(dt, 1).unwrap();
        let st = b.state(top).unwrap();
        v_max = v_max.max(st.velocity_w.length());
        w_max = w_max.max(st.angular_velocity_w.length());
        drift = drift.max((rel(&b) - start).length());
    }
    (v_max, w_max, drift)
}

#[test]
fn a_car_resting_on_another_at_240_hz_neither_moves_nor_creeps() {
    // B dropped 0.3 m onto A's roof, 20 s to settle, then 20 s watched. The lower car
    // sits slightly pitched on its suspension, so B's weight has a component along A's
    // roof; friction that only stopped the sliding within each step let it back every
    // step, and B crept (the sedan 1.4e-4 m/s, 2.8 mm in 20 s).
    for params in [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ] {
        let (v_max, _, drift) = stacked_rest(&params, &params, DT);
        let mass = params.mass;
        // At rest nothing moves: 1e-9 m/s and 1 um in 20 s are rounding (measured
        // 2e-14 m/s and 1e-15 m).
        assert!(
            v_max < 1e-9,
            "{mass} kg car on top moves at {v_max:.2e} m/s"
        );
        assert!(drift < 1e-6, "{mass} kg car on top crept {drift:.2e} m");
    }
}

/// The five stacks (each preset on itself, the SUV on the buggy and back) settled and
/// watched at step `dt` ([`stacked_rest`]): the car on top turns slower than `w_bound`
/// (rad/s) and moves less than `drift_bound` (m) on the lower one.
fn each_stack_rests_within(dt: f64, w_bound: f64, drift_bound: f64) {
    let (sedan, suv, buggy) = (
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    );
    for (lower, upper) in [
        (&sedan, &sedan),
        (&suv, &suv),
        (&buggy, &buggy),
        (&buggy, &suv),
        (&suv, &buggy),
    ] {
        let (_, w_max, drift) = stacked_rest(lower, upper, dt);
        let names = (lower.mass, upper.mass);
        let hz = 1.0 / dt;
        assert!(
            w_max < w_bound,
            "{names:?} kg at {hz:.0} Hz: the car on top turns at {w_max:.2e} rad/s"
        );
        assert!(
            drift < drift_bound,
            "{names:?} kg at {hz:.0} Hz: the car on top slid {drift:.2e} m"
        );
    }
}

#[test]
fn a_car_resting_on_another_at_a_30_hz_step_stays_where_it_settled() {
    // The five stacks at 1/30 s, where the pair's explicit springs are near the step's
    // stability limit in the two cars' coupled roll (the jitter before flipped the lower
    // car's roll rate every step, growing). The pair's dampers see the approach at the
    // end of the step under the springs and the upper car's weight; seeing only the
    // approach at its start, the car on top jittered at up to 2.6 rad/s and slid 2-36 cm
    // in 20 s (the sedan on itself: 2.6 rad/s, 36 cm). Not still now (measured up to
    // 0.23 rad/s and 1.5 cm, the buggy and the sedan on themselves), but a tenth of the
    // jitter before and put: 0.5 rad/s and 5 cm.
    each_stack_rests_within(1.0 / 30.0, 0.5, 0.05);
}

#[test]
fn a_car_resting_on_another_stops_rocking_at_a_60_hz_step() {
    // `upper` dropped 0.3 m onto `lower`'s roof, 20 s to settle, then 20 s watched at
    // 1/60 s. With explicit pair dampers the upper car rocked on the roof's corners for
    // good: 0.50 rad/s (buggy on buggy), 0.24 (suv), 0.03 (sedan), and the SUV on the
    // buggy at 1.9 rad/s, sliding 1.2 m. At rest the body neither turns nor slides:
    // 1e-5 rad/s and 0.1 mm in 20 s are 1e4 times below the rocking before (measured
    // after: under 1e-6 rad/s and 1e-6 m).
    each_stack_rests_within(1.0 / 60.0, 1e-5, 1e-4);
}

#[test]
fn a_car_resting_on_another_puts_its_weight_on_the_lower_cars_wheels() {
    // B dropped 0.3 m onto A's roof, aligned. After 5 s B rests on A: its box bottom
    // sits on A's box top, down by the sag of the n contact points, each two chassis
    // springs of m omega^2 / 4 in series: n (m omega^2 / 8) x = m g, x = 8 g / (n
    // omega^2) (2 cm at 5 Hz for the roof's 4 corners; B rests pitched by about 1 mrad,
    // its centre of mass ahead of its box's, which can add points on an edge). A's
    // wheels carry both cars: 2 m g.
    let terrain = Arc::new(Terrain::flat());
    let mut b = Batch::new(terrain);
    let model = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let m = b.models()[0].clone();
    let h = box_size(&m).z;
    let a = b.add_on_ground(model, 0.0, 0.0, 0.0, 0.0).unwrap();
    let z0 = b.state(a).unwrap().position_w.z;
    let top = b.add_on_ground(model, 0.0, 0.0, 0.0, 0.0).unwrap();
    let mut s = b.state(a).unwrap();
    s.position_w.z = z0 + h + 0.3;
    b.set_state(top, s).unwrap();
    b.set_vehicle_contact(true);
    // 5 s: the stack still bounces on A's suspension at 3 s (0.03 m/s at 1/4000 s);
    // the explicit pair dampers had over-damped it to 0.002 m/s at 1/240 s.
    for _ in 0..(5.0 / DT) as usize {
        b.step(DT, 1).unwrap();
    }
    let (sa, st) = (b.state(a).unwrap(), b.state(top).unwrap());
    let gap = st.position_w.z - sa.position_w.z;
    let omega = 2.0 * std::f64::consts::PI * m.params().chassis_contact_frequency_hz;
    let points = b.vehicle_contact_points_of(top).unwrap() as f64;
    let sag = 8.0 * m.params().gravity_w.length() / (points * omega * omega);
    // 2 mm: the spring force is exact at rest; the cars' pitch on their suspensions
    // moves the roof corners by a little.
    assert!(
        (gap - (h - sag)).abs() < 0.002,
        "B rests {gap} m above A; expected the box height {h} m less the sag {sag} m"
    );
    let weight = m.params().mass * m.params().gravity_w.length();
    let loads: f64 = sa.wheels.iter().map(|w| w.load).sum();
    // 1 %: both cars at rest, the suspension's damping settled.
    assert!(
        (loads / (2.0 * weight) - 1.0).abs() < 0.01,
        "A's wheels carry {loads} N; two cars weigh {}",
        2.0 * weight
    );
    assert!(
        st.velocity_w.length() < 0.01,
        "B still moving: {:?}",
        st.velocity_w
    );
}

/// A batch on the hills with vehicle contact on and `cars` cars of `models`: car `i`
/// is `place(i)` = (model index, x (m), y (m), yaw (rad), controls), on the ground.
fn contact_batch(
    threads: usize,
    models: &[VehicleParams],
    cars: usize,
    place: impl Fn(usize) -> (usize, f64, f64, f64, Controls),
) -> Batch {
    let mut b = Batch::new(Arc::new(scenes::bench_hills()));
    let ids: Vec<_> = models
        .iter()
        .map(|p| b.add_model(VehicleModel::new(p.clone()).unwrap()).unwrap())
        .collect();
    for i in 0..cars {
        let (m, x, y, yaw, c) = place(i);
        let id = b.add_on_ground(ids[m % ids.len()], x, y, yaw, 0.0).unwrap();
        b.set_controls(id, c).unwrap();
    }
    b.set_threads(threads).unwrap();
    b.set_vehicle_contact(true);
    b
}

/// Full throttle, or none for every `idle`-th car, and a steer of -1, -0.5, 0, 0.5 or
/// 1 depending on `i`.
fn crowd_controls(i: usize, idle: usize) -> Controls {
    Controls {
        throttle: if idle > 0 && i % idle == 0 { 0.0 } else { 1.0 },
        steer: ((i * 7) % 5) as f64 / 2.0 - 1.0,
        ..Controls::default()
    }
}

/// 24 cars of three models packed 1 m apart in a grid on the hills, driving and
/// steering into each other.
fn crowd(threads: usize) -> Batch {
    let models = [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ];
    contact_batch(threads, &models, 24, |i| {
        let (x, y) = ((i % 6) as f64 * 6.0, (i / 6) as f64 * 3.0);
        let yaw = if i % 2 == 0 { 0.0 } else { 3.1 };
        (i % 3, x, y, yaw, crowd_controls(i, 0))
    })
}

#[test]
fn results_with_vehicle_contact_are_the_same_bits_on_any_thread_count_and_after_a_restore() {
    let (mut one, mut two) = (crowd(1), crowd(2));
    let mut any = 0;
    let mut points = vec![0u32; one.len()];
    for _ in 0..120 {
        one.step(DT, 2).unwrap();
        two.step(DT, 2).unwrap();
        one.vehicle_contact_points(&mut points).unwrap();
        any += points.iter().filter(|&&p| p > 0).count();
    }
    assert!(any > 0, "no car touched another: the test checks nothing");
    for (s1, s2) in one.states().zip(two.states()) {
        assert_eq!(bits(&s1), bits(&s2));
    }
    // A restore, then removing and re-adding nothing: the same order of pair forces.
    let snap = one.snapshot();
    let mut back = crowd(2);
    back.restore(&snap).unwrap();
    for _ in 0..60 {
        one.step(DT, 1).unwrap();
        back.step(DT, 1).unwrap();
    }
    for (s1, s2) in one.states().zip(back.states()) {
        assert_eq!(bits(&s1), bits(&s2));
    }
    for s in one.states() {
        assert!(s.is_finite() && s.velocity_w.length() < 40.0, "{s:?}");
    }
}

/// 128 sedans parked 4.8 m by 2.1 m apart (their boxes a few cm apart), driving and
/// steering into their neighbours.
fn pile_up(threads: usize) -> Batch {
    contact_batch(threads, &[VehicleParams::sedan()], 128, |i| {
        let (x, y) = ((i % 16) as f64 * 4.8, (i / 16) as f64 * 2.1);
        (0, x, y, 0.0, crowd_controls(i, 3))
    })
}

#[test]
fn a_pile_up_shared_between_threads_steps_the_same_bits_as_on_one() {
    // Enough cars touch at once that the batch shares the pairs' narrow phase between
    // its threads: at least 64 cars touching means at least 32 touching pairs (each
    // pair touches two cars), the least the batch shares out.
    let (mut one, mut two) = (pile_up(1), pile_up(2));
    let mut points = vec![0u32; one.len()];
    let mut most = 0;
    for _ in 0..90 {
        one.step(DT, 1).unwrap();
        two.step(DT, 1).unwrap();
        one.vehicle_contact_points(&mut points).unwrap();
        most = most.max(points.iter().filter(|&&p| p > 0).count());
    }
    assert!(most >= 64, "at most {most} cars touched at once");
    for (s1, s2) in one.states().zip(two.states()) {
        assert_eq!(bits(&s1), bits(&s2));
    }
    for s in one.states() {
        assert!(s.is_finite() && s.velocity_w.length() < 20.0, "{s:?}");
    }
}

#[test]
fn adding_removing_resetting_and_teleporting_cars_in_a_crowd_keeps_any_thread_count_on_the_same_bits(
) {
    // Two batches, one and two threads, given the same random edits between steps:
    // cars added into the crowd, removed, reset elsewhere, the whole crowd teleported
    // (so the sort falls back to a full sort), compact rows toggled, and steps of 1-3.
    // After every step both hold the same bits, with enough cars touching at times
    // that the two-thread batch shares the narrow phase.
    let (mut one, mut two) = (pile_up(1), pile_up(2));
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % n
    };
    let mut points = vec![];
    let mut most = 0;
    for round in 0..60 {
        let pick = rnd(one.len() as u64) as usize;
        let (x, y) = (rnd(80) as f64, rnd(20) as f64);
        for b in [&mut one, &mut two] {
            let id = b.ids()[pick];
            match round % 6 {
                0 => {
                    let m = b.model_of(id).unwrap();
                    let new = b.add_on_ground(m, x, y, 0.3, 0.0).unwrap();
                    b.set_controls(new, crowd_controls(pick, 0)).unwrap();
                }
                1 => {
                    b.remove(id).unwrap();
                }
                2 => b.reset_on_ground(id, x, y, 1.0, 0.5).unwrap(),
                3 => {
                    // The whole crowd mirrored across y = 15 m: every car moves a long
                    // way through the sorted order, past the insertion sort's budget.
                    for id in b.ids().to_vec() {
                        let mut s = b.state(id).unwrap();
                        s.position_w.y = 30.0 - s.position_w.y;
                        b.set_state(id, s).unwrap();
                    }
                }
                4 => b.set_keep_wheel_vectors(round % 12 != 4),
                _ => {}
            }
            b.step(DT, 1 + (round % 3) as u32).unwrap();
        }
        assert_eq!(one.len(), two.len());
        points.resize(one.len(), 0);
        one.vehicle_contact_points(&mut points).unwrap();
        most = most.max(points.iter().filter(|&&p| p > 0).count());
        for (s1, s2) in one.states().zip(two.states()) {
            assert_eq!(bits(&s1), bits(&s2), "round {round}");
        }
    }
    assert!(most >= 64, "at most {most} cars touched at once");
    for s in one.states() {
        assert!(s.is_finite(), "{s:?}");
    }
}

#[test]
fn cars_that_never_meet_step_the_same_bits_with_vehicle_contact_on_or_off() {
    let terrain = Arc::new(scenes::bench_hills());
    let make = |contact: bool| {
        let mut b = Batch::new(terrain.clone());
        let m = b
            .add_model(VehicleModel::new(VehicleParams::suv()).unwrap())
            .unwrap();
        for i in 0..8 {
            let id = b
                .add_on_ground(m, i as f64 * 30.0 - 100.0, 0.0, 1.57, 0.0)
                .unwrap();
            b.set_controls(id, scenes::bench_fleet_controls(i, 0.0))
                .unwrap();
        }
        b.set_vehicle_contact(contact);
        b
    };
    let (mut on, mut off) = (make(true), make(false));
    for _ in 0..100 {
        on.step(DT, 4).unwrap();
        off.step(DT, 4).unwrap();
    }
    let mut points = vec![0u32; 8];
    on.vehicle_contact_points(&mut points).unwrap();
    assert_eq!(points, vec![0; 8]);
    for (a, b) in on.states().zip(off.states()) {
        assert_eq!(bits(&a), bits(&b));
    }
}

#[test]
fn vehicle_contact_points_need_one_slot_per_row() {
    let mut b = crowd(1);
    let mut short = vec![0u32; 3];
    assert!(b.vehicle_contact_points(&mut short).is_err());
    b.set_vehicle_contact(false);
    let mut points = vec![7u32; b.len()];
    b.vehicle_contact_points(&mut points).unwrap();
    assert_eq!(points, vec![0; b.len()], "off: no contact points");
}

#[test]
fn a_crowd_large_enough_for_bounds_on_the_threads_steps_the_same_bits_as_on_one() {
    // 4160 sedans, 65 rows of 64 parked 4.8 m by 2.1 m apart around the middle of the
    // hills (+-154 m by +-68 m, inside the 512 m grid): past the 4096 cars from which
    // the batch works out the broad phase's bounding boxes on its threads.
    let crowd = |threads| {
        contact_batch(threads, &[VehicleParams::sedan()], 4160, |i| {
            let (x, y) = ((i % 64) as f64 * 4.8 - 151.2, (i / 64) as f64 * 2.1 - 67.2);
            (0, x, y, 0.0, crowd_controls(i, 3))
        })
    };
    let (mut one, mut two) = (crowd(1), crowd(2));
    let mut points = vec![0u32; one.len()];
    let mut touching = 0;
    for _ in 0..12 {
        one.step(DT, 1).unwrap();
        two.step(DT, 1).unwrap();
        one.vehicle_contact_points(&mut points).unwrap();
        touching = touching.max(points.iter().filter(|&&p| p > 0).count());
    }
    assert!(
        touching > 0,
        "no car touched another: the test checks nothing"
    );
    for (s1, s2) in one.states().zip(two.states()) {
        assert_eq!(bits(&s1), bits(&s2));
    }
}
