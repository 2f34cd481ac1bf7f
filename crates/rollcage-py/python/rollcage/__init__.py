"""rollcage: a light-weight real-time vehicle simulation, from Python.

A rigid car on 3D terrain moved by closed-form forces (Lee, Baek, Lee & Ryu). The
simulation is the Rust core; this package is a thin face over it:

- :class:`VehicleParams` -- every parameter by name, presets ``sedan``/``suv``/``buggy``,
  :meth:`VehicleParams.from_spec` from a spec sheet;
- :class:`Terrain` -- plane, slope, heightfield from a numpy array, triangle mesh
  (:meth:`Terrain.mesh`, :meth:`Terrain.from_obj`: bridges, overhangs, walls), friction
  map (:class:`FrictionMap`), ramps and boxes, the canonical scenes;
- :class:`Batch` -- N vehicles stepped in one native call, state read into numpy arrays
  shaped (N, width) (new arrays or ``out=``);
- :class:`Vehicle` -- one car over a batch of one;
- :func:`load_scenario` -- TOML scenario files (``docs/scenarios.md``);
- ``rollcage.envs`` -- gymnasium environments (``rollcage/Drive-v0`` and a native vector
  env), registered on import when gymnasium is installed.

Units are SI; the world frame is Z up; the body frame is ISO 8855 (x forward, y left,
z up) from the centre of mass; quaternions are ``[x, y, z, w]`` (scalar last) and rotate
body vectors into the world; wheels are ordered FL, FR, RL, RR.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._rollcage import (
    MAX_ANGULAR_SPEED,
    MAX_LINEAR_SPEED,
    MAX_TIME_STEP,
    MIN_TIME_STEP,
    WHEEL_NAMES,
    Batch,
    FrictionMap,
    Scenario,
    Terrain,
    VehicleParams,
    __version__,
    builtin_scenarios,
    canonical_controls,
    canonical_runs,
    load_scenario,
    native_canonical_hash,
    run_canonical,
)

__all__ = [
    "MAX_ANGULAR_SPEED",
    "MAX_LINEAR_SPEED",
    "MAX_TIME_STEP",
    "MIN_TIME_STEP",
    "WHEEL_NAMES",
    "Batch",
    "FrictionMap",
    "Scenario",
    "Terrain",
    "Vehicle",
    "VehicleParams",
    "__version__",
    "builtin_scenarios",
    "canonical_controls",
    "canonical_runs",
    "load_scenario",
    "native_canonical_hash",
    "run_canonical",
]


class Vehicle:
    """One car: a :class:`Batch` of one vehicle with per-car accessors.

    It runs the same native step as any batch. State accessors return new arrays of
    shape (3,), (4,) etc. (SI units, world frame).

    Args:
        terrain: the ground (default flat asphalt).
        params: the car (default the sedan preset).
        x, y: start position on the ground (m, world).
        yaw: heading (rad from +x towards +y).
        lift: extra height above the resting ride height (m).
        speed: initial speed along the heading (m/s).
        dt: fixed step of :meth:`step` (s).
    """

    def __init__(
        self,
        terrain: Terrain | None = None,
        params: VehicleParams | None = None,
        *,
        x: float = 0.0,
        y: float = 0.0,
        yaw: float = 0.0,
        lift: float = 0.0,
        speed: float = 0.0,
        dt: float = 1.0 / 240.0,
    ) -> None:
        self.batch = Batch(terrain if terrain is not None else Terrain.flat(), dt=dt)
        self.batch.add_model(params if params is not None else VehicleParams.sedan())
        self.batch.add(0, x, y, yaw, lift, speed)
        self._controls = np.zeros((1, 3))
        self._handbrake = np.zeros(1)
        self._reverse = np.zeros(1, dtype=bool)

    @property
    def params(self) -> VehicleParams:
        """The car's parameters (a copy)."""
        return self.batch.model_params(0)

    def place_on_ground(
        self, x: float, y: float, yaw: float = 0.0, lift: float = 0.0, speed: float = 0.0
    ) -> None:
        """Puts the car at rest on the ground below (x, y) (m) facing ``yaw`` (rad),
        raised by ``lift`` (m), moving at ``speed`` (m/s); releases the controls."""
        self.batch.reset([0], [[x, y, yaw, lift]], [speed])

    def set_controls(
        self,
        throttle: float = 0.0,
        brake: float = 0.0,
        steer: float = 0.0,
        handbrake: float = 0.0,
        reverse: bool = False,
    ) -> None:
        """Sets the controls held for the following steps: throttle, brake, handbrake in
        [0, 1], steer in [-1, 1] (positive = left), reverse gear. Clamped to range; NaN
        raises ValueError."""
        self._controls[0] = (throttle, brake, steer)
        self._handbrake[0] = handbrake
        self._reverse[0] = reverse
        self.batch.set_controls(self._controls, self._handbrake, self._reverse)

    def step(self, n: int = 1, dt: float | None = None) -> None:
        """Advances ``n`` fixed steps of ``dt`` seconds (default the vehicle's dt)."""
        self.batch.step(n, dt)

    @property
    def position(self) -> np.ndarray:
        """Centre-of-mass position (m, world), shape (3,)."""
        return self.batch.positions().reshape(3)  # the one row, (1, 3) -> (3,)

    @property
    def quaternion(self) -> np.ndarray:
        """Orientation body to world, [x, y, z, w], shape (4,)."""
        return self.batch.quaternions().reshape(4)  # the one row, (1, 4) -> (4,)

    @property
    def velocity(self) -> np.ndarray:
        """Centre-of-mass velocity (m/s, world), shape (3,)."""
        return self.batch.velocities().reshape(3)  # the one row, (1, 3) -> (3,)

    @property
    def angular_velocity(self) -> np.ndarray:
        """Angular velocity (rad/s, world), shape (3,)."""
        return self.batch.angular_velocities().reshape(3)  # the one row, (1, 3) -> (3,)

    @property
    def wheel_contacts(self) -> np.ndarray:
        """Wheel on the ground (1.0/0.0), shape (4,) FL, FR, RL, RR."""
        return self.batch.wheel_contacts().reshape(4)  # the one row, (1, 4) -> (4,)

    @property
    def wheel_loads(self) -> np.ndarray:
        """Wheel normal loads (N), shape (4,)."""
        return self.batch.wheel_loads().reshape(4)  # the one row, (1, 4) -> (4,)

    def rangefinders(self, origins_b: npt.ArrayLike, directions_b: npt.ArrayLike, range: float) -> np.ndarray:
        """Distances (m), shape (K,): from each ray's origin (m, body frame) along its
        direction (body frame), both (K, 3), to the first ground or primitive within
        ``range`` (m); ``inf`` where there is none (:meth:`Batch.rangefinders`)."""
        return self.batch.rangefinders(origins_b, directions_b, range).reshape(-1)  # (1, K) -> (K,)

    @property
    def speed(self) -> float:
        """Speed (m/s)."""
        return float(np.linalg.norm(self.velocity))

    @property
    def heading(self) -> np.ndarray:
        """Body forward axis in the world, shape (3,)."""
        x, y, z, w = self.quaternion
        return np.array([1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)])

    @property
    def forward_speed(self) -> float:
        """Velocity along the heading (m/s, negative in reverse)."""
        return float(self.velocity @ self.heading)

    @property
    def time(self) -> float:
        """Simulated time of the car (s)."""
        return float(self.batch.field("time")[0])

    def state_hash(self) -> int:
        """Bit-exact hash of the whole state (the core's ``VehicleState::bit_hash``)."""
        return self.batch.state_hash(0)

    def to_bytes(self) -> bytes:
        """The car as a vehicle snapshot (the core's ``Vehicle::to_bytes``: parameters,
        full state, held controls and a fixed-step clock of this car's ``dt``, versioned
        and checksummed). The terrain is not in it. :meth:`from_bytes` continues from it
        bit for bit; the core and the C ABI (``rc_vehicle_restore``) read it too."""
        return self.batch.vehicle_to_bytes(0)

    @classmethod
    def from_bytes(cls, data: bytes, terrain: Terrain | None = None) -> Vehicle:
        """A car from a vehicle snapshot (:meth:`to_bytes`, or one written by the core or
        the C ABI) on ``terrain`` (default flat asphalt; pass the one it was saved on),
        stepping by the snapshot's ``dt``. A snapshot's accumulated frame time is not
        kept: this class steps by :meth:`step` only. Cut, changed, foreign or newer bytes
        raise ``ValueError``."""
        car = cls.__new__(cls)
        car._load(terrain if terrain is not None else Terrain.flat(), data)
        return car

    def _load(self, terrain: Terrain, data: bytes) -> None:
        self.batch = Batch.from_vehicle_bytes(terrain, data)
        held = self.batch.controls()
        self._controls = held[:, :3].copy()
        self._handbrake = held[:, 3].copy()
        self._reverse = self.batch.reverse_gears()

    def __getstate__(self) -> dict[str, object]:
        """Pickle support: the terrain and :meth:`to_bytes`."""
        return {"terrain": self.batch.terrain, "vehicle": self.to_bytes()}

    def __setstate__(self, state: dict[str, object]) -> None:
        terrain, data = state["terrain"], state["vehicle"]
        if not isinstance(terrain, Terrain) or not isinstance(data, bytes):
            raise ValueError("a pickled Vehicle holds a Terrain and vehicle snapshot bytes")
        self._load(terrain, data)


try:  # Register the gymnasium environments when gymnasium is installed.
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:  # pragma: no cover - gymnasium is optional
    pass
else:
    from . import envs as _envs  # noqa: F401  (registers rollcage/Drive-v0)
