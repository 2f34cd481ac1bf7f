//! Replay files: everything needed to reproduce a scenario run bit for bit without
//! the scenario file, its heightmaps or its drivers: the terrain, and per vehicle its
//! parameters, initial state, the controls applied at every step and the hash of its
//! final state. [`crate::run::run_recorded`] writes one; [`play`] steps it again and
//! [`Played::mismatches`] says whether every final state came out bit-identical.
//!
//! The byte format (version [`REPLAY_VERSION`], little-endian, layout in
//! `docs/reliability.md`) reuses the core's snapshot pieces ([`rollcage::snapshot`]).
//! Reading never panics: a cut, changed, foreign or newer file is a [`ReplayError`].

use rollcage::snapshot::{self, Reader, SnapshotError, Writer};
use rollcage::{Terrain, Vehicle, VehicleParams, VehicleState};

use crate::run::{LockstepCar, RunError, RunResult, Steps};

/// First 8 bytes of a replay file.
pub const REPLAY_MAGIC: [u8; 8] = *b"RCREPLAY";
/// Version of the replay format this build writes (and the newest it reads): the
/// vehicle-contact flag always present, and the parameters with the anti-roll bars.
pub const REPLAY_VERSION: u32 = 3;

/// The replay version with the vehicle-contact flag (written only when contact was on)
/// and the parameters before the anti-roll bars: still read.
pub const REPLAY_VERSION_WITH_CONTACT_FLAG: u32 = 2;

/// The first replay version, without the vehicle-contact flag or the anti-roll bars:
/// still read.
pub const REPLAY_VERSION_WITHOUT_CONTACT: u32 = 1;

/// A recorded run.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    /// Name of the scenario it was recorded from.
    pub scenario: String,
    /// Step (s).
    pub dt: f64,
    /// Steps per vehicle.
    pub steps: u64,
    /// A telemetry row every this many steps.
    pub record_every: u64,
    /// The terrain, in full.
    pub terrain: Terrain,
    /// The vehicles, in the scenario's order.
    pub vehicles: Vec<ReplayVehicle>,
    /// Whether the vehicles collided with each other (stepped together).
    pub vehicle_contact: bool,
}

/// One recorded vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayVehicle {
    /// Label.
    pub name: String,
    /// Parameters.
    pub params: VehicleParams,
    /// State before the first step.
    pub initial: VehicleState,
    /// Controls applied at each step (validated: clamped, not NaN), `steps` of them.
    pub controls: Vec<rollcage::Controls>,
    /// [`VehicleState::bit_hash`] of the state after the last step, as recorded.
    pub final_hash: u64,
}

/// Why a replay file cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayError(pub SnapshotError);

impl std::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "not a usable replay: {}", self.0)
    }
}

impl std::error::Error for ReplayError {}

impl From<SnapshotError> for ReplayError {
    fn from(e: SnapshotError) -> Self {
        ReplayError(e)
    }
}

impl Replay {
    /// The file's bytes: a frame (magic `RCREPLAY`, version, length, FNV-1a checksum)
    /// around the scenario name, dt, steps, record_every, the terrain, and the vehicles.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new();
        w.str(&self.scenario);
        w.f64(self.dt);
        w.u64(self.steps);
        w.u64(self.record_every);
        w.u32(u32::from(self.vehicle_contact));
        w.bytes(&snapshot::terrain_bytes(&self.terrain));
        w.len(self.vehicles.len());
        for v in &self.vehicles {
            w.str(&v.name);
            snapshot::write_params(&mut w, &v.params);
            snapshot::write_state(&mut w, &v.initial);
            w.u64(v.final_hash);
            w.len(v.controls.len());
            for c in &v.controls {
                snapshot::write_controls(&mut w, c);
            }
        }
        snapshot::frame(&REPLAY_MAGIC, REPLAY_VERSION, &w.into_bytes())
    }

    /// Reads [`Replay::to_bytes`], checking the frame, then that the content is usable:
    /// a valid step, valid parameters, finite states, one control per step.
    pub fn from_bytes(bytes: &[u8]) -> Result<Replay, ReplayError> {
        let what = "rollcage replay";
        let (version, body) = snapshot::unframe_versions(
            bytes,
            &REPLAY_MAGIC,
            REPLAY_VERSION_WITHOUT_CONTACT..=REPLAY_VERSION,
            what,
        )?;
        let layout = if version == REPLAY_VERSION {
            snapshot::ParamsLayout::WithAntiRoll
        } else {
            snapshot::ParamsLayout::BeforeAntiRoll
        };
        let bad = |m: String| ReplayError(SnapshotError::Invalid(m));
        let mut r = Reader::new(body);
        let scenario = r.str()?.to_string();
        let dt = r.f64()?;
        rollcage::step::check_time_step(dt).map_err(|e| bad(format!("dt: {e}")))?;
        let steps = r.u64()?;
        let record_every = r.u64()?;
        if record_every == 0 {
            return Err(bad("record_every is 0".into()));
        }
        let vehicle_contact = match version {
            REPLAY_VERSION_WITHOUT_CONTACT => false,
            // Version 2 wrote the flag only when contact was on.
            REPLAY_VERSION_WITH_CONTACT_FLAG => match r.u32()? {
                1 => true,
                v => return Err(bad(format!("vehicle contact flag is {v}, not 1"))),
            },
            _ => match r.u32()? {
                0 => false,
                1 => true,
                v => return Err(bad(format!("vehicle contact flag is {v}, not 0 or 1"))),
            },
        };
        let terrain_bytes = r.bytes()?;
        let mut tr = Reader::new(terrain_bytes);
        let terrain = snapshot::read_terrain(&mut tr)?;
        tr.finish()?;
        let n = r.count(8)?;
        let mut vehicles = Vec::with_capacity(n);
        for k in 0..n {
            let name = r.str()?.to_string();
            let params = snapshot::read_params_in(&mut r, layout)?;
            params
                .validate()
                .map_err(|e| bad(format!("vehicle {k} ({name}): {e}")))?;
            let initial = snapshot::read_state(&mut r)?;
            let final_hash = r.u64()?;
            let count = r.count(snapshot::CONTROLS_BYTES)?;
            if count as u64 != steps {
                return Err(bad(format!(
                    "vehicle {k} ({name}): {count} controls for {steps} steps"
                )));
            }
            let mut controls = Vec::with_capacity(count);
            for _ in 0..count {
                controls.push(snapshot::read_controls(&mut r)?);
            }
            vehicles.push(ReplayVehicle {
                name,
                params,
                initial,
                controls,
                final_hash,
            });
        }
        r.finish()?;
        Ok(Replay {
            scenario,
            dt,
            steps,
            record_every,
            terrain,
            vehicles,
            vehicle_contact,
        })
    }
}

/// A vehicle whose replayed final state differs from the recorded one.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// Label.
    pub name: String,
    /// Hash in the file.
    pub recorded: u64,
    /// Hash of the replayed final state.
    pub replayed: u64,
}

/// The result of [`play`].
#[derive(Clone, Debug)]
pub struct Played {
    /// Telemetry and summaries, as [`crate::run::run`] gives them.
    pub result: RunResult,
    /// Final-state hashes per vehicle (name, recorded, replayed).
    pub hashes: Vec<Mismatch>,
}

impl Played {
    /// The vehicles whose final state is not bit-identical to the recording.
    pub fn mismatches(&self) -> Vec<&Mismatch> {
        self.hashes
            .iter()
            .filter(|m| m.recorded != m.replayed)
            .collect()
    }
}

/// Steps every vehicle of `replay` from its initial state under its logged controls.
pub fn play(replay: &Replay, progress: &mut dyn FnMut(u64, u64)) -> Result<Played, RunError> {
    let total = replay.steps * replay.vehicles.len() as u64;
    let mut done = 0;
    if replay.vehicle_contact {
        let cars: Vec<LockstepCar<'_>> = replay
            .vehicles
            .iter()
            .map(|v| LockstepCar {
                name: &v.name,
                params: &v.params,
                initial: v.initial,
            })
            .collect();
        let steps = Steps {
            name: "",
            terrain: &replay.terrain,
            dt: replay.dt,
            steps: replay.steps,
            record_every: replay.record_every,
        };
        let (vehicles, finals) = steps.lockstep(
            &cars,
            &mut |i, k, _, _| {
                let v = &replay.vehicles[i];
                v.controls.get(k as usize).copied().ok_or_else(|| {
                    RunError(format!("vehicle {}: the control log ends early", v.name))
                })
            },
            &mut |_, _| {},
            &mut |n| {
                done += n;
                progress(done, total);
            },
        )?;
        let hashes = replay
            .vehicles
            .iter()
            .zip(&finals)
            .map(|(v, s)| Mismatch {
                name: v.name.clone(),
                recorded: v.final_hash,
                replayed: s.bit_hash(),
            })
            .collect();
        progress(total, total);
        return Ok(Played {
            result: RunResult { vehicles },
            hashes,
        });
    }
    let mut vehicles = Vec::new();
    let mut hashes = Vec::new();
    for v in &replay.vehicles {
        let mut car = Vehicle::new(v.params.clone())
            .map_err(|e| RunError(format!("vehicle {}: {e}", v.name)))?;
        car.state = v.initial;
        let steps = Steps {
            name: &v.name,
            terrain: &replay.terrain,
            dt: replay.dt,
            steps: replay.steps,
            record_every: replay.record_every,
        };
        let mut k = 0;
        let vr = steps.drive(
            &mut car,
            &mut |_, _| {
                let c = v.controls.get(k).copied().ok_or_else(|| {
                    RunError(format!("vehicle {}: the control log ends early", v.name))
                })?;
                k += 1;
                Ok(c)
            },
            &mut |_| {},
            &mut |n| {
                done += n;
                progress(done, total);
            },
        )?;
        hashes.push(Mismatch {
            name: v.name.clone(),
            recorded: v.final_hash,
            replayed: car.state.bit_hash(),
        });
        vehicles.push(vr);
    }
    progress(total, total);
    Ok(Played {
        result: RunResult { vehicles },
        hashes,
    })
}
