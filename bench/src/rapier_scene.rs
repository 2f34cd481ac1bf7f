//! The benchmark scene in rapier3d: the same heightfield samples as a `HeightField`
//! collider, the same spawn poses and controls, one `DynamicRayCastVehicleController`
//! per car. World Z-up like rollcage (gravity -Z, up axis 2, forward axis 0).

use std::sync::Arc;
use std::time::Instant;

use rapier3d::control::{DynamicRayCastVehicleController, WheelTuning};
use rapier3d::parry::utils::Array2;
use rapier3d::prelude::*;
use rollcage::{scenes, Ground, Terrain, VehicleModel};

use crate::{CarEnd, Config, Engine, RunResult, Sanity};

/// A rapier world with its vehicles.
pub struct RapierFleet {
    world: PhysicsWorld,
    cars: Vec<DynamicRayCastVehicleController>,
    max_steer: f32,
    drive_per_front_wheel: f32,
    pool: rayon::ThreadPool,
}

/// The ground collider: rollcage's heightfield samples, as rapier's heightfield (rows
/// along local z, columns along local x, heights along local y, centred on the origin),
/// rotated +90 degrees about x so local y is world z and local z is world -y.
fn ground_collider(terrain: &Terrain) -> Collider {
    let Ground::Heightfield(hf) = terrain.ground() else {
        panic!("the benchmark scene is a heightfield");
    };
    let (nx, ny) = (hf.nx(), hf.ny());
    let ext = hf.extent();
    assert!(
        (hf.origin()[0] + 0.5 * ext[0]).abs() < 1e-9
            && (hf.origin()[1] + 0.5 * ext[1]).abs() < 1e-9,
        "rapier's heightfield is centred on its origin"
    );
    // Row r (local z = -ext/2 + r cell) is world y = +ext/2 - r cell: rollcage row ny-1-r.
    let mut data = vec![0.0f32; nx * ny];
    let h = hf.heights();
    for r in 0..ny {
        for col in 0..nx {
            // Array2 is column-major: element (r, col) at col * nrows + r.
            data[col * ny + r] = h[(ny - 1 - r) * nx + col] as f32;
        }
    }
    let heights = Array2::new(ny, nx, data);
    ColliderBuilder::heightfield(heights, Vector::new(ext[0] as f32, 1.0, ext[1] as f32))
        .rotation(Vector::new(core::f32::consts::FRAC_PI_2, 0.0, 0.0))
        .collision_groups(InteractionGroups::new(
            Group::GROUP_1,
            Group::ALL,
            InteractionTestMode::And,
        ))
        .friction(1.0)
        .build()
}

impl RapierFleet {
    pub fn new(terrain: &Terrain, n: usize, cuboid: bool, threads: usize) -> RapierFleet {
        let params = crate::sedan();
        let model = VehicleModel::new(params.clone()).expect("valid sedan");
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.insert_collider(ground_collider(terrain), None);
        let mass = params.mass as f32;
        let i = params.inertia_b;
        let inertia = Vector::new(
            i.rows[0][0] as f32,
            i.rows[1][1] as f32,
            i.rows[2][2] as f32,
        );
        let chassis = params.chassis;
        // Suspension set to the sedan's: rapier's stiffness and damping are per unit
        // chassis mass (its force is k * compression * mass), so the sedan's
        // Ks = (m / 4) w^2 per wheel is k = w^2 / 4.
        let w = 2.0 * std::f64::consts::PI * params.suspension_frequency_hz;
        let k = (0.25 * w * w) as f32;
        let c = (2.0 * params.suspension_damping_ratio * 0.25 * w) as f32;
        let tuning = WheelTuning {
            suspension_stiffness: k,
            suspension_compression: c,
            suspension_damping: c,
            max_suspension_travel: params.suspension_travel as f32,
            side_friction_stiffness: 1.0,
            friction_slip: params.tyre_grip as f32,
            max_suspension_force: (2.0 * params.mass * 9.81) as f32,
        };
        let mut cars = Vec::with_capacity(n);
        for idx in 0..n {
            let (x, y, yaw) = scenes::bench_fleet_spawn(idx, n);
            let s = rollcage::spawn_state(&model, terrain, x, y, yaw, 0.0);
            let p = s.position_w;
            let mut rb = RigidBodyBuilder::dynamic()
                .pose(Pose::new(
                    Vector::new(p.x as f32, p.y as f32, p.z as f32),
                    Vector::new(0.0, 0.0, yaw as f32),
                ))
                .can_sleep(false);
            if !cuboid {
                rb =
                    rb.additional_mass_properties(MassProperties::new(Vector::ZERO, mass, inertia));
            }
            let handle = world.insert_body(rb);
            if cuboid {
                let e = chassis.half_extents;
                let cb = chassis.center_b;
                let volume = 8.0 * e.x * e.y * e.z;
                let collider = ColliderBuilder::cuboid(e.x as f32, e.y as f32, e.z as f32)
                    .translation(Vector::new(cb.x as f32, cb.y as f32, cb.z as f32))
                    .density((params.mass / volume) as f32)
                    .collision_groups(InteractionGroups::new(
                        Group::GROUP_2,
                        Group::GROUP_1,
                        InteractionTestMode::And,
                    ))
                    .build();
                world.insert_collider(collider, Some(handle));
            }
            let mut car = DynamicRayCastVehicleController::new(handle);
            car.index_up_axis = 2;
            car.index_forward_axis = 0;
            for m in params.wheel_mounts_b {
                car.add_wheel(
                    Vector::new(m.x as f32, m.y as f32, m.z as f32),
                    Vector::new(0.0, 0.0, -1.0),
                    // forward = normal x axle must be +x with normal +z: axle = -y.
                    Vector::new(0.0, -1.0, 0.0),
                    params.suspension_rest_length as f32,
                    params.wheel_radius as f32,
                    &tuning,
                );
            }
            cars.push(car);
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        RapierFleet {
            world,
            cars,
            max_steer: params.max_steer_angle as f32,
            // Same propulsion as rollcage's front-wheel-drive sedan at full throttle,
            // shared by the two front wheels (N).
            drive_per_front_wheel: (0.5 * params.drive_force) as f32,
            pool,
        }
    }

    /// One 1/60 s frame: controls for `frame`, then `substeps` steps of dt.
    pub fn frame(&mut self, frame: usize, substeps: u32) {
        let t = frame as f64 / 60.0;
        for (i, car) in self.cars.iter_mut().enumerate() {
            let c = scenes::bench_fleet_controls(i, t);
            let wheels = car.wheels_mut();
            for (w, wheel) in wheels.iter_mut().enumerate() {
                if w < 2 {
                    wheel.steering = c.steer as f32 * self.max_steer;
                    wheel.engine_force = c.throttle as f32 * self.drive_per_front_wheel;
                }
            }
        }
        let dt = (1.0 / (60.0 * substeps as f64)) as f32;
        self.world.integration_parameters.dt = dt;
        let (world, cars) = (&mut self.world, &mut self.cars);
        self.pool.install(|| {
            for _ in 0..substeps {
                for car in cars.iter_mut() {
                    let queries = world.broad_phase.as_query_pipeline_mut(
                        world.narrow_phase.query_dispatcher(),
                        &mut world.bodies,
                        &mut world.colliders,
                        QueryFilter::exclude_dynamic(),
                    );
                    car.update_vehicle(dt, queries);
                }
                world.step();
            }
        });
    }

    pub fn sanity(&self, terrain: &Terrain) -> Sanity {
        Sanity::check(
            terrain,
            self.cars.iter().map(|car| {
                let b = &self.world.bodies[car.chassis];
                let p = b.translation();
                CarEnd {
                    position: [p.x as f64, p.y as f64, p.z as f64],
                    speed: b.linvel().length() as f64,
                    up_z: (*b.rotation() * Vector::new(0.0, 0.0, 1.0)).z as f64,
                }
            }),
        )
    }
}

pub fn run(terrain: &Arc<Terrain>, c: &Config) -> RunResult {
    let mut fleet = RapierFleet::new(terrain, c.n, c.engine == Engine::RapierCuboid, c.threads);
    // Warm-up: the first step builds the broad phase, so the first casts find ground.
    fleet.world.step();
    for f in 0..crate::WARMUP_FRAMES {
        fleet.frame(f, c.substeps);
    }
    let start = Instant::now();
    for f in crate::WARMUP_FRAMES..crate::WARMUP_FRAMES + c.frames {
        fleet.frame(f, c.substeps);
    }
    let seconds = start.elapsed().as_secs_f64();
    RunResult {
        seconds,
        sane: fleet.sanity(terrain),
    }
}

/// Builds and steps a fleet, then reads (peak RSS, RSS) while it is alive.
pub fn run_and_measure_rss(terrain: &Arc<Terrain>, c: &Config) -> (u64, u64) {
    let mut fleet = RapierFleet::new(terrain, c.n, c.engine == Engine::RapierCuboid, c.threads);
    fleet.world.step();
    for f in 0..c.frames {
        fleet.frame(f, c.substeps);
    }
    let r = crate::rss();
    std::hint::black_box(&fleet);
    r
}
