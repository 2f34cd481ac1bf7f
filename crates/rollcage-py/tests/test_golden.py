"""The Python face reproduces the native bits: every canonical run, through the batch
binding, ends in the golden state hash pinned by crates/rollcage/tests/golden.json (the
one list of goldens, also read by the Rust and wasm tests)."""

import json
from pathlib import Path

import numpy as np
import pytest

import rollcage

GOLDEN_JSON = Path(__file__).resolve().parents[2] / "rollcage" / "tests" / "golden.json"


def goldens() -> dict[str, int]:
    runs = json.loads(GOLDEN_JSON.read_text())["runs"]
    found = {r["name"]: int(r["hash"], 16) for r in runs}
    assert found, f"no golden hashes in {GOLDEN_JSON}"
    return found


RUNS = {r["name"]: r for r in rollcage.canonical_runs()}


def test_every_canonical_run_has_a_golden_and_the_same_names():
    assert set(goldens()) == set(RUNS)


@pytest.mark.parametrize("name", sorted(RUNS))
def test_canonical_run_through_the_batch_binding_reproduces_its_golden_hash(name):
    assert rollcage.run_canonical(name) == goldens()[name]
    assert rollcage.native_canonical_hash(name) == goldens()[name]


def test_canonical_run_on_two_threads_gives_the_same_bits():
    assert rollcage.run_canonical("hills_weave", threads=2) == goldens()["hills_weave"]


@pytest.mark.parametrize("name", sorted(RUNS))
def test_canonical_run_stepped_from_python_with_numpy_controls_reproduces_its_golden(name):
    run = RUNS[name]
    batch = rollcage.Batch(rollcage.Terrain.scene(run["scene"]), dt=run["dt"])
    batch.add_model(rollcage.VehicleParams(run["preset"]))
    x, y, yaw, lift = run["spawn"]
    batch.add(0, x, y, yaw, lift, run["initial_speed"])
    schedule = rollcage.canonical_controls(name)
    assert schedule.shape == (run["steps"], 5)
    controls = np.zeros((1, 3))
    handbrake = np.zeros(1)
    reverse = np.zeros(1, dtype=bool)
    for row in schedule:
        controls[0] = row[:3]
        handbrake[0] = row[3]
        reverse[0] = row[4] > 0.5
        batch.set_controls(controls, handbrake, reverse)
        batch.step(1)
    assert batch.state_hash(0) == goldens()[name]


def test_a_different_control_sequence_gives_a_different_hash():
    # The check above can fail: change one step's steer by a tiny amount.
    run = RUNS["suv_rollover"]
    batch = rollcage.Batch(rollcage.Terrain.scene(run["scene"]), dt=run["dt"])
    batch.add_model(rollcage.VehicleParams(run["preset"]))
    x, y, yaw, lift = run["spawn"]
    batch.add(0, x, y, yaw, lift, run["initial_speed"])
    schedule = rollcage.canonical_controls("suv_rollover")
    schedule[100, 2] = 0.999
    for row in schedule:
        batch.set_controls(row[None, :3], row[3:4])
        batch.step(1)
    assert batch.state_hash(0) != goldens()["suv_rollover"]
