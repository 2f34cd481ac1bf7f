"""VehicleParams: every field by name, presets, spec sheets, the core's validation."""

import math
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

import rollcage
from rollcage import VehicleParams

STUB = Path(rollcage.__file__).with_name("_rollcage.pyi")


def test_every_field_reads_and_writes_back_by_name():
    p = VehicleParams.sedan()
    assert len(VehicleParams.FIELDS) == 34
    for name in VehicleParams.FIELDS:
        value = getattr(p, name)
        setattr(p, name, value)
        assert getattr(p, name) == value
    assert p == VehicleParams.sedan()


def test_setting_a_field_changes_the_vehicle():
    p = VehicleParams.sedan()
    p.mass = 1600.0
    p.gravity_w = (0.0, 0.0, -9.0)
    p.wheel_mounts_b = [[1.2, 0.8, 0.0], [1.2, -0.8, 0.0], [-1.6, 0.8, 0.0], [-1.6, -0.8, 0.0]]
    p.drive = "all"
    p.readings_friction_limit = False
    assert p.mass == 1600.0 and p.gravity_w == (0.0, 0.0, -9.0)
    assert p.wheel_mounts_b[2] == (-1.6, 0.8, 0.0) and p.drive == "all"
    assert p.to_dict()["readings_friction_limit"] is False
    assert p != VehicleParams.sedan()
    p.validate()


def test_wheel_discs_are_a_ground_reading_and_unknown_readings_are_refused():
    p = VehicleParams.sedan()
    p.readings_ground_plane = "wheel_disc"
    assert p.readings_ground_plane == "wheel_disc"
    p.validate()
    with pytest.raises(ValueError, match="'per_wheel', 'three_contact_plane' or 'wheel_disc'"):
        p.readings_ground_plane = "disc"


def test_presets_differ_and_validate():
    sedan, suv, buggy = VehicleParams.sedan(), VehicleParams.suv(), VehicleParams.buggy()
    assert (sedan.mass, suv.mass, buggy.mass) == (1500.0, 2000.0, 650.0)
    assert (suv.drive, buggy.drive) == ("all", "rear")
    assert VehicleParams("suv") == suv and set(VehicleParams.PRESETS) == {"sedan", "suv", "buggy"}
    for p in (sedan, suv, buggy):
        p.validate()


def test_constructor_takes_field_overrides():
    p = VehicleParams("buggy", mass=700.0, tyre_grip=1.1)
    assert p.mass == 700.0 and p.tyre_grip == 1.1 and p.drive == "rear"


def test_invalid_parameters_raise_the_core_message_as_value_error():
    p = VehicleParams.sedan()
    p.mass = -1.0
    with pytest.raises(ValueError, match=r"invalid vehicle parameter `mass`: -1 is outside \[1, 100000\]"):
        p.validate()
    batch = rollcage.Batch(rollcage.Terrain.flat())
    with pytest.raises(ValueError, match="`mass`"):
        batch.add_model(p)
    p = VehicleParams.sedan()
    p.wheel_radius = float("nan")
    with pytest.raises(ValueError, match="wheel_radius"):
        p.validate()


def test_from_spec_follows_the_sheet_and_rejects_bad_sheets():
    p = VehicleParams.from_spec(mass=1200.0, top_speed_kmh=180.0, drive="all")
    assert p.mass == 1200.0 and p.drive == "all"
    assert VehicleParams.from_spec().drag_constant > 0
    with pytest.raises(ValueError, match="spec.top_speed_kmh"):
        VehicleParams.from_spec(top_speed_kmh=90.0)
    with pytest.raises(ValueError, match="drive"):
        VehicleParams.from_spec(drive="sideways")


def test_wrong_types_and_unknown_fields_are_refused_by_name():
    p = VehicleParams.sedan()
    with pytest.raises(TypeError, match="`mass` must be a number"):
        p.mass = "heavy"
    with pytest.raises(TypeError, match="`gravity_w` must be 3 numbers"):
        p.gravity_w = (0.0, -9.8)
    with pytest.raises(TypeError, match="`wheel_mounts_b` must be 4x3"):
        p.wheel_mounts_b = [[0.0, 0.0, 0.0]]
    with pytest.raises(ValueError, match="spring_mode"):
        p.spring_mode = "springy"
    with pytest.raises(AttributeError, match="no field `masss`"):
        p.masss = 3.0
    with pytest.raises(AttributeError, match="no field `colour`"):
        _ = p.colour
    with pytest.raises(ValueError, match="unknown preset"):
        VehicleParams("truck")


def test_params_pickle_round_trip():
    p = VehicleParams("suv", mass=2100.0)
    assert pickle.loads(pickle.dumps(p)) == p


def test_the_stub_declares_every_field():
    text = STUB.read_text()
    cls = text[text.index("class VehicleParams") : text.index("class Terrain")]
    declared = set(re.findall(r"^    (\w+): ", cls, flags=re.M))
    assert set(VehicleParams.FIELDS) <= declared


def test_anti_roll_bars_cut_the_roll_of_a_car_parked_across_a_slope_as_their_stiffness_predicts():
    # A sedan with and without bars, braked across a 10 degree slope rising to its left,
    # side by side in one batch. The body rolls by W sin(a) h / (K - W cos(a) h), K the
    # roll stiffness: the springs' sum Ks y^2 plus each bar's stiffness times its track
    # squared. The roll is the compression difference across an axle over its track.
    angle = math.radians(10.0)
    plain = VehicleParams.sedan()
    barred = VehicleParams("sedan", anti_roll_stiffness_front=30000.0, anti_roll_stiffness_rear=10000.0)
    batch = rollcage.Batch(rollcage.Terrain.slope(angle, math.pi / 2))
    batch.add(batch.add_model(plain))
    batch.add(batch.add_model(barred))
    batch.set_controls([0.0, 1.0, 0.0])
    batch.step(8 * 240, 1.0 / 240.0)
    m = plain.wheel_mounts_b
    track = m[0][1] - m[1][1]
    d = batch.wheel_compressions()
    rolls = (d[:, 1] - d[:, 0]) / track
    # Corner springs Ks = m_corner (2 pi f)^2, the corner masses by the lever rule.
    xf, xr = m[0][0], m[2][0]
    front = plain.mass * -xr / (xf - xr)
    omega2 = (2 * math.pi * plain.suspension_frequency_hz) ** 2
    k_springs = 2 * (0.5 * front + 0.5 * (plain.mass - front)) * omega2 * (track / 2) ** 2
    k_bars = k_springs + (30000.0 + 10000.0) * track**2
    normal = (0.0, -math.sin(angle), math.cos(angle))
    h = np.asarray(batch.positions()) @ np.asarray(normal)
    weight = plain.mass * 9.80665
    for roll, k, height in zip(rolls, (k_springs, k_bars), h):
        expected = weight * math.sin(angle) * height / (k - weight * math.cos(angle) * height)
        # 2 %: first order in the roll (0.02 rad), and the compressions are measured along
        # the tilted suspension axes.
        assert roll == pytest.approx(expected, rel=0.02)
    assert rolls[1] < 0.5 * rolls[0]


def test_a_negative_anti_roll_bar_is_refused_by_name():
    p = VehicleParams.sedan()
    p.anti_roll_stiffness_rear = -1.0
    with pytest.raises(ValueError, match="anti_roll_stiffness_rear"):
        p.validate()
