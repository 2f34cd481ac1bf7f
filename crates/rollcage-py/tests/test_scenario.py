"""Scenario files load through rollcage-scenario and run or fill a batch."""

from pathlib import Path

import numpy as np
import pytest

import rollcage

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"


def test_a_scenario_file_loads_and_runs_with_its_drivers():
    sc = rollcage.load_scenario(str(SCENARIOS / "braking_ice_vs_asphalt.toml"))
    assert sc.name == "braking_ice_vs_asphalt" and sc.steps == round(sc.duration / sc.dt)
    vehicles = sc.vehicles()
    assert len(vehicles) >= 2 and isinstance(vehicles[0]["params"], rollcage.VehicleParams)
    runs = sc.run()
    by_name = {r["name"]: r for r in runs}
    assert set(by_name) == {v["name"] for v in vehicles}
    stops = {n: r["summary"]["stopping_distance_m"] for n, r in by_name.items()}
    # Ice stops in a far longer distance than asphalt (Kf 0.1 vs 0.9).
    assert max(stops.values()) > 4 * min(stops.values())
    r = runs[0]
    m = r["t"].shape[0]
    assert r["position_w"].shape == (m, 3) and r["rotation_wb"].shape == (m, 4) and r["controls"].shape == (m, 4)


def test_builtin_scenarios_load_by_name_and_fill_a_batch():
    assert "rollover" in rollcage.builtin_scenarios()
    sc = rollcage.load_scenario("rollover")
    b = sc.batch()
    assert len(b) == len(sc.vehicles()) and b.dt == sc.dt
    speeds = np.linalg.norm(b.velocities(), axis=1)
    assert np.allclose(speeds, [v["speed"] for v in sc.vehicles()])
    b.step(10)


def test_a_bad_scenario_file_names_the_line_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nduration = 1.0\n[terrain.ground.flat]\n[[vehicles]]\npreset = "tank"\n[vehicles.driver.braking]\nspeed = 1.0\nat = 0.1\n')
    with pytest.raises(ValueError, match=r"bad.toml:5:\d+.*preset"):
        rollcage.load_scenario(str(bad))
    with pytest.raises(ValueError, match="no such file"):
        rollcage.load_scenario(str(tmp_path / "missing.toml"))
