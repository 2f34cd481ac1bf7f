//! The batch: N vehicles stepped together equal N single vehicles, whatever the thread
//! count; ids are generation-checked; bad input is an error; and the benchmark scene is
//! physically sane, so a fast benchmark number cannot come from a broken simulation.

use std::sync::Arc;

use rollcage::batch::{Batch, BatchError, Field};
use rollcage::{scenes, Controls, Terrain, Vehicle, VehicleModel, VehicleParams, VehicleState};

const DT: f64 = 1.0 / 240.0;

/// Bit-for-bit comparison of two full states: `Debug` prints every field, and an f64's
/// `Debug` form round-trips exactly (it also tells -0.0 from 0.0, unlike `==`).
fn bits(s: &VehicleState) -> String {
    format!("{s:?}")
}

/// A fleet of `n` mixed cars (sedan, SUV, buggy) on the benchmark hills.
fn fleet(terrain: &Arc<Terrain>, n: usize) -> Batch {
    fleet_of(
        terrain,
        n,
        [
            VehicleParams::sedan(),
            VehicleParams::suv(),
            VehicleParams::buggy(),
        ],
    )
}

/// A fleet of `n` cars cycling through `presets`, spawned and driven as the benchmark.
fn fleet_of(terrain: &Arc<Terrain>, n: usize, presets: [VehicleParams; 3]) -> Batch {
    let mut b = Batch::new(terrain.clone());
    let models = presets.map(|p| b.add_model(VehicleModel::new(p).unwrap()).unwrap());
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        let id = b.add_on_ground(models[i % 3], x, y, yaw, 0.0).unwrap();
        b.set_controls(id, scenes::bench_fleet_controls(i, 0.0))
            .unwrap();
    }
    b
}

/// Drives a batch for `frames` frames of 4 steps, updating the controls each frame as
/// the benchmark does.
fn drive(b: &mut Batch, frames: usize) {
    for f in 0..frames {
        let t = f as f64 * 4.0 * DT;
        for (i, id) in b.ids().to_vec().into_iter().enumerate() {
            b.set_controls(id, scenes::bench_fleet_controls(i, t))
                .unwrap();
        }
        b.step(DT, 4).unwrap();
    }
}

#[test]
fn a_batch_of_n_equals_n_single_vehicle_runs_bit_for_bit() {
    let terrain = Arc::new(scenes::bench_hills());
    let n = 24;
    let mut batch = fleet(&terrain, n);
    let presets = [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ];
    let mut singles: Vec<Vehicle> = (0..n)
        .map(|i| {
            let mut v = Vehicle::new(presets[i % 3].clone()).unwrap();
            v.state = batch.state_at(i);
            v
        })
        .collect();
    drive(&mut batch, 120);
    for (i, v) in singles.iter_mut().enumerate() {
        for f in 0..120 {
            v.set_controls(scenes::bench_fleet_controls(i, f as f64 * 4.0 * DT))
                .unwrap();
            v.step_n(&terrain, DT, 4).unwrap();
        }
    }
    for (i, v) in singles.iter().enumerate() {
        // Same function, same inputs, same order of operations: no tolerance.
        assert_eq!(bits(&batch.state_at(i)), bits(&v.state), "vehicle {i}");
    }
    // Guard against a vacuous pass: the cars did move.
    assert!(batch.states().all(|s| s.speed() > 1.0));
}

#[test]
fn zero_steps_change_no_state_with_or_without_threads_and_contact_but_a_bad_dt_is_refused() {
    // `step(dt, 0)` returns before any work (the threads are not woken); no state may
    // change, with vehicle contact on or off, and `dt` is still checked.
    let terrain = Arc::new(scenes::bench_hills());
    for (threads, contact) in [(1, false), (2, false), (2, true)] {
        let mut b = fleet(&terrain, 12);
        b.set_threads(threads).unwrap();
        b.set_vehicle_contact(contact);
        drive(&mut b, 5);
        let before: Vec<String> = (0..b.len()).map(|r| bits(&b.state_at(r))).collect();
        b.step(DT, 0).unwrap();
        let after: Vec<String> = (0..b.len()).map(|r| bits(&b.state_at(r))).collect();
        assert_eq!(before, after, "threads {threads}, contact {contact}");
        assert!(matches!(b.step(f64::NAN, 0), Err(BatchError::Step(_))));
    }
}

#[test]
fn steps_below_a_microsecond_are_refused_and_one_microsecond_keeps_piled_up_cars_finite() {
    // The random C ABI test stepped five cars in one pose, in the air and moving, vehicle
    // contact on, by 2.2e-308 s: the contact's stop of the approach (momentum over dt
    // times the points) overflowed and every state turned to NaN. Steps below
    // MIN_TIME_STEP are now refused, leaving the states as they were; at the smallest
    // accepted step the same pile-up steps to finite states, the stop changing each
    // velocity by at most the approach (a few m/s here).
    let mut b = Batch::new(Arc::new(Terrain::flat()));
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let first = b.add_on_ground(m, 0.0, 0.0, 0.0, 0.0).unwrap();
    let mut s = b.state(first).unwrap();
    s.position_w.z = 0.857;
    s.velocity_w = rollcage::Vec3::new(-0.58, 0.13, 2.157);
    b.set_state(first, s).unwrap();
    for _ in 0..4 {
        b.add(m, s).unwrap();
    }
    b.set_vehicle_contact(true);
    let before: Vec<String> = (0..b.len()).map(|r| bits(&b.state_at(r))).collect();
    for dt in [f64::MIN_POSITIVE, 1e-300, 0.99 * rollcage::MIN_TIME_STEP] {
        assert!(matches!(b.step(dt, 1), Err(BatchError::Step(_))), "{dt}");
    }
    let after: Vec<String> = (0..b.len()).map(|r| bits(&b.state_at(r))).collect();
    assert_eq!(before, after);
    b.step(rollcage::MIN_TIME_STEP, 50).unwrap();
    for r in 0..b.len() {
        let s = b.state_at(r);
        assert!(
            s.position_w.is_finite() && s.velocity_w.is_finite(),
            "row {r}: {s:?}"
        );
        assert!(s.velocity_w.length() < 10.0, "row {r}: {:?}", s.velocity_w);
    }
}

#[test]
fn results_are_bit_identical_for_one_two_and_three_threads() {
    let terrain = Arc::new(scenes::bench_hills());
    let n = 100; // not a multiple of the chunk size, so chunk edges are exercised
    let mut runs = Vec::new();
    // Without the `parallel` feature only one thread exists; the comparison is then
    // between three one-thread runs (still a determinism check).
    let counts = if cfg!(feature = "parallel") {
        [1, 2, 3]
    } else {
        [1, 1, 1]
    };
    for threads in counts {
        let mut b = fleet(&terrain, n);
        b.set_threads(threads).unwrap();
        assert_eq!(b.threads(), threads);
        drive(&mut b, 60);
        runs.push(b.states().map(|s| bits(&s)).collect::<Vec<_>>());
    }
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);
}

#[test]
fn a_removed_vehicle_s_id_is_stale_even_after_its_slot_is_reused() {
    let terrain = Arc::new(Terrain::flat());
    let mut b = Batch::new(terrain);
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let a = b.add_on_ground(m, 0.0, 0.0, 0.0, 0.0).unwrap();
    let c = b.add_on_ground(m, 10.0, 0.0, 0.0, 0.0).unwrap();
    b.remove(a).unwrap();
    assert_eq!(b.remove(a), Err(BatchError::StaleId(a)));
    // The last row moved into the removed row; its id still finds it.
    assert_eq!(b.row(c).unwrap(), 0);
    assert_eq!(b.state(c).unwrap().position_w.x, 10.0);
    let d = b.add_on_ground(m, 20.0, 0.0, 0.0, 0.0).unwrap();
    assert_eq!(d.index(), a.index(), "the free slot is reused");
    assert_ne!(d, a);
    assert_eq!(
        b.set_controls(a, Controls::throttle(1.0)),
        Err(BatchError::StaleId(a))
    );
    assert!(b.state(a).is_err() && b.contains(d) && b.len() == 2);
    assert_eq!(b.ids(), &[c, d]);
}

#[test]
fn bad_time_steps_nan_controls_and_bad_shapes_are_errors_that_change_nothing() {
    let terrain = Arc::new(scenes::bench_hills());
    let mut b = fleet(&terrain, 5);
    let before: Vec<_> = b.states().map(|s| bits(&s)).collect();
    for dt in [0.0, -DT, f64::NAN, f64::INFINITY, 1.0] {
        assert!(matches!(b.step(dt, 1), Err(BatchError::Step(_))), "dt {dt}");
    }
    let id = b.ids()[2];
    let old = b.controls(id).unwrap();
    let nan = Controls {
        steer: f64::NAN,
        ..Controls::default()
    };
    assert!(matches!(
        b.set_controls(id, nan),
        Err(BatchError::Control { .. })
    ));
    assert_eq!(b.controls(id).unwrap(), old);
    let mut rows = vec![0.5; 5 * 4];
    rows[4 * 3 + 1] = f64::NAN;
    assert!(matches!(
        b.set_controls_rows(&rows),
        Err(BatchError::Control { row: 3, .. })
    ));
    assert_eq!(b.controls(b.ids()[0]).unwrap().throttle, 0.4, "unchanged");
    assert!(matches!(
        b.set_controls_rows(&rows[..7]),
        Err(BatchError::WrongLength { expected: 20, .. })
    ));
    let mut out = vec![0.0; 14];
    assert!(b.copy_field(Field::Position, &mut out).is_err());
    let mut s = b.state(id).unwrap();
    s.velocity_w.x = f64::NAN;
    assert_eq!(b.set_state(id, s), Err(BatchError::NonFiniteState));
    // Finite but faster than the bounds (1e308 m/s turned to NaN in one step).
    let mut s = b.state(id).unwrap();
    s.velocity_w.z = -1e308;
    assert!(matches!(
        b.set_state(id, s),
        Err(BatchError::TooFast { .. })
    ));
    let mut s = b.state(id).unwrap();
    s.angular_velocity_w.x = 1.02 * rollcage::MAX_ANGULAR_SPEED;
    assert!(matches!(
        b.set_state(id, s),
        Err(BatchError::TooFast { .. })
    ));
    assert_eq!(b.states().map(|s| bits(&s)).collect::<Vec<_>>(), before);
}

#[test]
fn the_step_clamps_speed_to_max_linear_speed_and_keeps_the_direction() {
    // A drag-free car falling at 999.99 m/s, 500 m over flat ground: gravity adds
    // g dt = 0.041 m/s in a 1/240 s step, and the integrator holds the speed at the
    // bound (to 1e-9 m/s, the rescale's rounding), still straight down.
    let params = VehicleParams {
        drag_constant: 0.0,
        ..VehicleParams::sedan()
    };
    let flat = Terrain::flat();
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, 500.0);
    car.state.velocity_w = rollcage::Vec3::new(0.0, 0.0, -999.99);
    car.step(&flat, DT).unwrap();
    let v = car.state.velocity_w;
    assert!(
        (v.length() - rollcage::MAX_LINEAR_SPEED).abs() < 1e-9,
        "{v:?}"
    );
    assert!(v.x.abs() < 1e-9 && v.y.abs() < 1e-9, "{v:?}");
    // A state written in by hand beyond the bounds (the batch would refuse it) is
    // brought to them before the step, in its own direction (to 5e-5: gravity's g dt
    // turns a horizontal 1000 m/s by 4.1e-5 rad; drag acts along the velocity).
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, 100.0);
    let v0 = rollcage::Vec3::new(3000.0, -4000.0, 0.0);
    car.state.velocity_w = v0;
    car.step(&flat, DT).unwrap();
    let v = car.state.velocity_w;
    assert!(v.length() <= rollcage::MAX_LINEAR_SPEED, "{v:?}");
    let (dir, want) = (v * (1.0 / v.length()), v0 * (1.0 / v0.length()));
    assert!((dir - want).length() < 5e-5, "{dir:?} vs {want:?}");
    // Even 1e308 m/s and 1e300 rad/s (whose drag and gyroscopic terms, and squared
    // lengths, would overflow) step to finite states within the bounds, the velocity
    // still along +y (to 1e-3 across and 0.1 m/s down: gravity's 0.04 m/s in a step).
    car.state.velocity_w = rollcage::Vec3::new(0.0, 1e308, 0.0);
    car.state.angular_velocity_w = rollcage::Vec3::new(1e300, 0.0, 0.0);
    car.step(&flat, DT).unwrap();
    assert!(
        car.state.is_finite() && car.state.speeds_within_bounds(),
        "{:?}",
        car.state
    );
    let v = car.state.velocity_w;
    assert!(v.y > 990.0 && v.x.abs() < 1e-3 && v.z.abs() < 0.1, "{v:?}");
}

#[test]
fn field_views_are_row_major_with_the_documented_widths() {
    let terrain = Arc::new(scenes::bench_hills());
    let mut b = fleet(&terrain, 7);
    drive(&mut b, 30);
    for field in Field::ALL {
        let mut out = vec![f64::NAN; b.len() * field.width()];
        b.copy_field(field, &mut out).unwrap();
        assert!(out.iter().all(|v| v.is_finite()), "{}", field.name());
    }
    let (mut pos, mut rot, mut contact) = (vec![0.0; 21], vec![0.0; 28], vec![0.0; 28]);
    b.positions(&mut pos).unwrap();
    b.rotations(&mut rot).unwrap();
    b.wheel_contacts(&mut contact).unwrap();
    for (r, s) in b.states().enumerate() {
        assert_eq!(&pos[3 * r..3 * r + 3], &s.position_w.to_array());
        assert_eq!(&rot[4 * r..4 * r + 4], &s.rotation_wb.to_array());
        for w in 0..4 {
            assert_eq!(contact[4 * r + w] == 1.0, s.wheels[w].in_contact);
        }
    }
}

#[test]
fn body_frame_fields_rotate_back_to_the_world_values_and_read_together_as_one_call() {
    let terrain = Arc::new(scenes::bench_hills());
    let mut b = fleet(&terrain, 9);
    drive(&mut b, 120); // two seconds: moving, turning, pitched on the hills
    let n = b.len();
    let fields = [
        Field::Position,
        Field::VelocityBody,
        Field::AngularVelocityBody,
        Field::WorldDownBody,
        Field::RotationMatrix,
    ];
    let w = 3 + 3 + 3 + 3 + 9;
    let mut all = vec![f64::NAN; n * w];
    b.copy_fields(&fields, &mut all).unwrap();
    for (r, s) in b.states().enumerate() {
        let row = &all[r * w..(r + 1) * w];
        assert_eq!(
            &row[0..3],
            &s.position_w.to_array(),
            "row {r}: position first"
        );
        let m = &row[12..21];
        let body_to_world = |v: &[f64]| -> [f64; 3] {
            core::array::from_fn(|i| m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2])
        };
        // R v_b = v_w: the body components are the world vector in the body axes. A
        // unit-quaternion rotation and its matrix agree to a few ulps of the
        // magnitudes here (<= 20 m/s, <= 5 rad/s), hence 1e-12.
        for (body, world) in [
            (&row[3..6], s.velocity_w.to_array()),
            (&row[6..9], s.angular_velocity_w.to_array()),
            (&row[9..12], [0.0, 0.0, -1.0]),
        ] {
            let back = body_to_world(body);
            for k in 0..3 {
                assert!(
                    (back[k] - world[k]).abs() < 1e-12,
                    "row {r}: {back:?} vs {world:?}"
                );
            }
        }
        // A car driving forward on gentle hills: body x carries the speed, the car is
        // upright, so down in the body is close to -z (tilt under 25 degrees here).
        let v_b = &row[3..6];
        assert!(
            v_b[0] > 0.5 * s.velocity_w.length(),
            "row {r}: forward speed {v_b:?}"
        );
        assert!(
            row[11] < -(25f64.to_radians().cos()),
            "row {r}: tilt {:?}",
            &row[9..12]
        );
    }
    // Each field of the combined read equals its own read.
    let mut single = vec![0.0; n * 3];
    b.copy_field(Field::VelocityBody, &mut single).unwrap();
    for r in 0..n {
        assert_eq!(&single[3 * r..3 * r + 3], &all[r * w + 3..r * w + 6]);
    }
    assert!(matches!(
        b.copy_fields(&fields, &mut vec![0.0; n * w - 1]),
        Err(BatchError::WrongLength { .. })
    ));
}

#[test]
fn the_benchmark_fleet_stays_on_the_hills_upright_and_at_bounded_speed() {
    let terrain = Arc::new(scenes::bench_hills());
    let n = 64;
    // The benchmark's car: the 1500 kg sedan.
    let mut b = fleet_of(&terrain, n, [(); 3].map(|_| VehicleParams::sedan()));
    if cfg!(feature = "parallel") {
        b.set_threads(2).unwrap();
    }
    // 30 s of driving at dt = 1/240, controls updated at 60 Hz as in the benchmark.
    let mut top_speed: f64 = 0.0;
    for second in 0..30 {
        drive(&mut b, 60);
        for (i, s) in b.states().enumerate() {
            assert!(s.is_finite(), "car {i} at {second} s");
            let p = s.position_w;
            // Still over the 512 m grid (it spans +-256 m) ...
            assert!(
                p.x.abs() < 250.0 && p.y.abs() < 250.0,
                "car {i} left: {p:?}"
            );
            // ... with the centre of mass between 0.2 m and 1.5 m above the ground:
            // resting ride height is about 0.5 m; hills of +-2 m over tens of metres
            // give no jumps, so a car outside that band fell through or took off.
            let ground = terrain.height_at(p.x, p.y).unwrap();
            let above = p.z - ground;
            assert!(
                (0.2..1.5).contains(&above),
                "car {i}: {above} m above ground"
            );
            // Gentle hills and a 40 % throttle: nobody rolls (tilt < 30 degrees).
            assert!(s.tilt() < 30f64.to_radians(), "car {i} tilted {}", s.tilt());
            top_speed = top_speed.max(s.speed());
        }
    }
    // Circling at a few tens of metres radius on grip of about 0.9 bounds the speed
    // near sqrt(0.9 g R); 40 m/s would mean runaway energy.
    assert!(top_speed < 40.0, "top speed {top_speed} m/s");
    assert!(
        top_speed > 3.0,
        "the cars must actually drive: {top_speed} m/s"
    );
    let on_ground = b
        .states()
        .filter(|s| s.wheels.iter().all(|w| w.in_contact))
        .count();
    assert!(
        on_ground * 10 >= n * 9,
        "only {on_ground} of {n} on 4 wheels"
    );
}

#[cfg(not(feature = "parallel"))]
#[test]
fn without_the_parallel_feature_more_than_one_thread_is_an_error() {
    let mut b = Batch::new(Arc::new(Terrain::flat()));
    assert!(matches!(b.set_threads(2), Err(BatchError::Threads(_))));
    assert_eq!(b.threads(), 1);
}

#[test]
fn more_threads_than_the_limit_are_refused_and_the_count_is_kept() {
    let mut b = Batch::new(Arc::new(scenes::bench_hills()));
    assert!(matches!(
        b.set_threads(rollcage::batch::MAX_THREADS + 1),
        Err(BatchError::TooManyThreads(257))
    ));
    assert_eq!(b.threads(), 1);
}

#[test]
fn room_for_more_contact_pairs_than_the_limit_is_refused() {
    let mut b = Batch::new(Arc::new(Terrain::flat()));
    let most = rollcage::batch::MAX_CONTACT_PAIRS;
    assert_eq!(b.reserve_contact_pairs(most), Ok(()));
    assert_eq!(
        b.reserve_contact_pairs(most + 1),
        Err(BatchError::TooManyContactPairs(most + 1))
    );
}

#[test]
fn a_replaced_model_keeps_every_state_and_steps_them_under_the_new_parameters() {
    let terrain = Arc::new(scenes::bench_hills());
    // Four sedans on three (equal) models, driven 10 frames; `twin` is the same fleet.
    let sedans = || {
        let mut b = fleet_of(&terrain, 4, [(); 3].map(|_| VehicleParams::sedan()));
        drive(&mut b, 10);
        b
    };
    let (mut b, mut twin) = (sedans(), sedans());
    let before = b.states().collect::<Vec<_>>();
    let heavy = VehicleParams {
        mass: 2.0 * VehicleParams::sedan().mass,
        ..VehicleParams::sedan()
    };
    let m = b.model_id(0).unwrap();
    b.set_model(m, VehicleModel::new(heavy.clone()).unwrap())
        .unwrap();
    assert_eq!(
        b.states().collect::<Vec<_>>(),
        before,
        "replacing the model changes no state"
    );
    assert_eq!(b.models()[0].params().mass, heavy.mass);
    b.step(DT, 1).unwrap();
    twin.step(DT, 1).unwrap();
    // Row 0 is on model 0 (fleet_of cycles models): it now steps as a heavier car.
    assert_ne!(bits(&b.state_at(0)), bits(&twin.state_at(0)));
    assert_eq!(
        bits(&b.state_at(1)),
        bits(&twin.state_at(1)),
        "model 1 untouched"
    );
    // A model id of another batch with more models names no model here.
    let mut other = Batch::new(terrain.clone());
    for _ in 0..5 {
        other
            .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
            .unwrap();
    }
    let unknown = other.model_id(4).unwrap();
    assert!(matches!(
        b.set_model(unknown, VehicleModel::new(heavy).unwrap()),
        Err(BatchError::UnknownModel(_))
    ));
}

/// `s` with the wheels' world vectors as a batch without them reports them: NaN.
fn without_vectors(s: &VehicleState) -> VehicleState {
    let nan = rollcage::Vec3::new(f64::NAN, f64::NAN, f64::NAN);
    let mut s = *s;
    for w in &mut s.wheels {
        w.contact_point_w = nan;
        w.contact_normal_w = nan;
        w.tyre_force_w = nan;
    }
    s
}

#[test]
fn dropping_the_wheel_vectors_changes_no_other_number_of_any_trajectory() {
    let terrain = Arc::new(scenes::bench_hills());
    let (mut full, mut lean) = (fleet(&terrain, 30), fleet(&terrain, 30));
    lean.set_keep_wheel_vectors(false);
    assert!(full.keeps_wheel_vectors() && !lean.keeps_wheel_vectors());
    #[cfg(feature = "parallel")]
    lean.set_threads(2).unwrap();
    // Remove and reset some cars mid-run in both, so every row operation is exercised.
    drive(&mut full, 30);
    drive(&mut lean, 30);
    for b in [&mut full, &mut lean] {
        let id = b.ids()[3];
        b.remove(id).unwrap();
        let id = b.ids()[5];
        b.reset_on_ground(id, 10.0, -20.0, 1.0, 0.1).unwrap();
        b.set_controls(id, Controls::throttle(0.8)).unwrap();
    }
    drive(&mut full, 60);
    drive(&mut lean, 60);
    assert_eq!(lean.len(), 29);
    for (r, (a, b)) in full.states().zip(lean.states()).enumerate() {
        assert_eq!(bits(&without_vectors(&a)), bits(&b), "row {r}");
        assert!(a
            .wheels
            .iter()
            .any(|w| w.in_contact && w.contact_point_w.is_finite()));
    }
    let mut a = vec![0.0; full.len() * Field::ALL.iter().map(|f| f.width()).sum::<usize>()];
    let mut b = a.clone();
    full.copy_fields(&Field::ALL, &mut a).unwrap();
    lean.copy_fields(&Field::ALL, &mut b).unwrap();
    assert_eq!(
        a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        "every field is the same bits"
    );
    // Snapshots carry the NaN vectors; restored into a full batch they read NaN until
    // the step writes them (here every wheel is on the ground, so one step writes all),
    // and then the two batches agree bit for bit again.
    let mut back = Batch::from_snapshot(terrain.clone(), &lean.snapshot()).unwrap();
    assert!(back.keeps_wheel_vectors());
    assert!(back.state_at(0).wheels[0].contact_point_w.x.is_nan());
    back.step(DT, 1).unwrap();
    full.step(DT, 1).unwrap();
    for (r, (a, b)) in full.states().zip(back.states()).enumerate() {
        assert_eq!(bits(&a), bits(&b), "row {r} after one step");
    }
}

#[test]
fn without_the_wheel_vectors_a_vehicle_takes_at_most_512_bytes() {
    // Issue 3's bound for state plus per-vehicle parameters (the models are shared):
    // a million cars in 1 GiB.
    let lean = Batch::bytes_per_vehicle(false);
    assert!(lean <= 512, "{lean} B");
    assert!(lean * 1_000_000 <= 1 << 30);
    // The full rows are the whole VehicleState; the difference is the 12 vectors.
    let full = Batch::bytes_per_vehicle(true);
    assert!(full >= core::mem::size_of::<VehicleState>());
    assert!(full - lean >= 12 * 24);
}

/// A driver that steers each car towards the origin at half throttle: a function of the
/// state alone, as a controller run through `for_each_row` must be.
fn towards_origin(s: &VehicleState) -> Controls {
    let p = s.position_w;
    let h = s.heading_w();
    // Sine of the angle from the heading to the direction of the origin (+ = left).
    let to = rollcage::Vec3::new(-p.x, -p.y, 0.0).normalize_or_zero();
    let cross = h.x * to.y - h.y * to.x;
    Controls {
        throttle: 0.5,
        steer: (2.0 * cross).clamp(-1.0, 1.0),
        ..Controls::default()
    }
}

#[test]
fn a_controller_run_through_for_each_row_on_two_threads_drives_as_one_run_in_a_loop() {
    let terrain = Arc::new(scenes::bench_hills());
    let (mut par, mut ser) = (fleet(&terrain, 40), fleet(&terrain, 40));
    #[cfg(feature = "parallel")]
    par.set_threads(2).unwrap();
    par.set_keep_wheel_vectors(false); // the callback sees expanded compact rows too
    let mut next = vec![(usize::MAX, Controls::default()); 40];
    for _ in 0..40 {
        par.for_each_row(&mut next, |row, model, s, out| {
            assert!(model.params().mass > 0.0);
            *out = (row, towards_origin(s));
        })
        .unwrap();
        for (r, &(row, c)) in next.iter().enumerate() {
            assert_eq!(row, r, "each slot is given the call of its own row");
            par.set_controls(par.ids()[r], c).unwrap();
        }
        let serial: Vec<Controls> = ser.states().map(|s| towards_origin(&s)).collect();
        for (r, c) in serial.into_iter().enumerate() {
            ser.set_controls(ser.ids()[r], c).unwrap();
        }
        par.step(DT, 4).unwrap();
        ser.step(DT, 4).unwrap();
    }
    for (r, (a, b)) in par.states().zip(ser.states()).enumerate() {
        assert_eq!(bits(&a), bits(&without_vectors(&b)), "row {r}");
    }
    // The cars did turn: the controller is not a no-op.
    assert!(next.iter().any(|(_, c)| c.steer.abs() > 0.1));
    let mut short = vec![0u8; 39];
    assert_eq!(
        par.for_each_row(&mut short, |_, _, _, _| {}),
        Err(BatchError::WrongLength {
            expected: 40,
            got: 39
        })
    );
}

#[test]
fn a_read_with_a_visit_on_two_threads_equals_the_serial_read_and_visits_each_row_once() {
    let terrain = Arc::new(scenes::bench_hills());
    let mut b = fleet(&terrain, 50);
    drive(&mut b, 60);
    let fields = [Field::Position, Field::VelocityBody, Field::WheelInContact];
    let (n, w) = (b.len(), 3 + 3 + 4);
    let mut serial = vec![0.0; n * w];
    b.copy_fields(&fields, &mut serial).unwrap();
    for compact in [false, true] {
        b.set_keep_wheel_vectors(!compact);
        #[cfg(feature = "parallel")]
        b.set_threads(2).unwrap();
        let mut out = vec![f64::NAN; n * w];
        // Each slot gets (its row, the forward speed it was shown, calls made).
        let mut seen = vec![(usize::MAX, f64::NAN, 0u32); n];
        b.copy_fields_and_visit(&fields, &mut out, &mut seen, |row, values, slot| {
            *slot = (row, values[3], slot.2 + 1);
        })
        .unwrap();
        // Compact rows keep every field read here, so the bits are the same.
        assert_eq!(out, serial, "compact {compact}");
        for (r, &(row, speed, calls)) in seen.iter().enumerate() {
            assert_eq!(
                (row, calls),
                (r, 1),
                "row {r} visited once, in its own slot"
            );
            assert_eq!(speed, serial[r * w + 3], "row {r} shown its own values");
        }
    }
    // The cars were pulling away after 1 s at 40 % throttle (a read of zeros would
    // pass the checks above too).
    assert!((0..n).all(|r| serial[r * w + 3] > 0.2), "{serial:?}");
    let mut short = vec![0u8; n - 1];
    assert_eq!(
        b.copy_fields_and_visit(&fields, &mut vec![0.0; n * w], &mut short, |_, _, _| {}),
        Err(BatchError::WrongLength {
            expected: n,
            got: n - 1
        })
    );
    assert!(matches!(
        b.copy_fields_and_visit(
            &fields,
            &mut vec![0.0; n * w + 1],
            &mut vec![0u8; n],
            |_, _, _| {}
        ),
        Err(BatchError::WrongLength { .. })
    ));
}

#[test]
fn a_read_of_listed_rows_equals_those_rows_of_the_full_read_and_a_missing_row_is_refused() {
    let terrain = Arc::new(scenes::bench_hills());
    let mut b = fleet(&terrain, 12);
    drive(&mut b, 30);
    let fields = [Field::Position, Field::RotationMatrix];
    let w = 12;
    let mut all = vec![0.0; b.len() * w];
    b.copy_fields(&fields, &mut all).unwrap();
    let rows = [7, 0, 7, 11];
    let mut some = vec![f64::NAN; rows.len() * w];
    b.copy_fields_of_rows(&fields, &rows, &mut some).unwrap();
    for (k, &r) in rows.iter().enumerate() {
        assert_eq!(
            &some[k * w..(k + 1) * w],
            &all[r * w..(r + 1) * w],
            "row {r}"
        );
    }
    let mut untouched = vec![-1.0; 2 * w];
    assert_eq!(
        b.copy_fields_of_rows(&fields, &[3, 12], &mut untouched),
        Err(BatchError::NoRow { row: 12, len: 12 })
    );
    assert!(untouched.iter().all(|&v| v == -1.0), "nothing written");
    assert!(matches!(
        b.copy_fields_of_rows(&fields, &[3], &mut vec![0.0; w + 1]),
        Err(BatchError::WrongLength { .. })
    ));
}

#[test]
fn a_read_shared_between_threads_equals_the_read_on_one() {
    use rollcage::batch::MIN_ROWS_TO_SHARE_A_READ;
    let terrain = Arc::new(scenes::bench_hills());
    let n = MIN_ROWS_TO_SHARE_A_READ + 7; // past the size that is shared out
    let mut b = fleet(&terrain, n);
    drive(&mut b, 5);
    let fields = [Field::Position, Field::RotationMatrix, Field::WheelLoad];
    let w = 3 + 9 + 4;
    let mut one = vec![0.0; n * w];
    b.copy_fields(&fields, &mut one).unwrap();
    #[cfg(feature = "parallel")]
    b.set_threads(2).unwrap();
    let mut shared = vec![f64::NAN; n * w];
    b.copy_fields_on_threads(&fields, &mut shared).unwrap();
    assert_eq!(shared, one);
    // The wheels carry the cars (a read of zeros would pass the comparison too).
    assert!((0..n).all(|r| one[r * w + 12..r * w + 16].iter().sum::<f64>() > 5000.0));
    assert!(matches!(
        b.copy_fields_on_threads(&fields, &mut vec![0.0; n * w - 1]),
        Err(BatchError::WrongLength { .. })
    ));
}
