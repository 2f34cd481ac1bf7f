"""Typed stubs of the native module ``rollcage._rollcage`` (import ``rollcage``).

Shapes are written (N, width) with N the number of vehicles (rows) of a batch; every
array is float64 unless stated; SI units; world frame Z up; body frame ISO 8855
(x forward, y left, z up); quaternions [x, y, z, w] (scalar last), body to world;
wheels FL, FR, RL, RR. Inputs accept any array-like of real numbers (converted once);
``out=`` arrays must be float64, C-contiguous, writeable and exactly the shape.
Errors: wrong shape -> ValueError, wrong type/dtype -> TypeError (both name the
argument and the expected shape); NaN controls and invalid parameters -> ValueError.
"""

import os
from typing import ClassVar, Literal, Sequence, final

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

__all__ = [
    "VehicleParams",
    "Terrain",
    "FrictionMap",
    "Batch",
    "Scenario",
    "load_scenario",
    "builtin_scenarios",
    "canonical_runs",
    "canonical_controls",
    "run_canonical",
    "native_canonical_hash",
    "DriveTaskCore",
    "MAX_ANGULAR_SPEED",
    "MAX_LINEAR_SPEED",
    "MAX_TIME_STEP",
    "MIN_TIME_STEP",
    "WHEEL_NAMES",
    "__version__",
]

# Stub-only aliases (private: the native module has no such names).
_Vec3: TypeAlias = tuple[float, float, float]
_ArrayLike: TypeAlias = npt.ArrayLike
_F64: TypeAlias = npt.NDArray[np.float64]
_SurfaceLike: TypeAlias = str | float
"""A surface name (asphalt, wet_asphalt, gravel, grass, snow, ice) or a Kf in [0, 1]."""

MAX_ANGULAR_SPEED: float
MAX_LINEAR_SPEED: float
MAX_TIME_STEP: float
MIN_TIME_STEP: float
"""Largest accepted step (s)."""
WHEEL_NAMES: list[str]
"""['front_left', 'front_right', 'rear_left', 'rear_right']."""
__version__: str

@final
class VehicleParams:
    """Everything that defines a vehicle (the core's ``VehicleParams``). Every field of
    ``FIELDS`` is an attribute; setting checks the type only, ``validate()`` and
    ``Batch.add_model`` check values (ValueError naming the field)."""

    PRESETS: list[str]
    """['sedan', 'suv', 'buggy']."""
    FIELDS: list[str]
    """Every field name, in declaration order."""
    mass: float
    """kg, [1, 1e5]"""
    inertia_b: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
    """kg m^2, body frame, symmetric positive definite 3x3"""
    wheel_mounts_b: tuple[_Vec3, _Vec3, _Vec3, _Vec3]
    """m, body frame from the CoM, FL, FR, RL, RR"""
    wheel_radius: float
    """m, (0, 2]"""
    suspension_rest_length: float
    """m, (0, 2]: mount to wheel centre at full droop"""
    suspension_travel: float
    """m, (0, rest length]: compression before the bump stop"""
    spring_mode: Literal['frequency_and_damping', 'stiffness_and_damping']
    """which pair of suspension constants applies"""
    suspension_frequency_hz: float
    """Hz, (0, 10]: corner natural frequency"""
    suspension_damping_ratio: float
    """[0, 2], 1 = critical"""
    suspension_stiffness: float
    """Ks, N/m per wheel (stiffness_and_damping mode)"""
    suspension_damping: float
    """Kd, N s/m per wheel (stiffness_and_damping mode)"""
    anti_roll_stiffness_front: float
    """N/m of left-right compression difference, front axle's anti-roll bar; 0 = none"""
    anti_roll_stiffness_rear: float
    """N/m, rear axle's anti-roll bar; 0 = none"""
    max_steer_angle: float
    """rad, [0, 1.2]: road-wheel angle at full steer"""
    ackermann: float
    """[0, 1]: share of Ackermann geometry"""
    cornering_constant: float
    """Ka of eq. (5), 1/m, (0, 10]"""
    tyre_grip: float
    """(0, 3]: multiplier on the surface's Kf"""
    drive_force: float
    """E of eq. (7), N at full throttle on mu = 1"""
    drive: Literal['front', 'rear', 'all']
    """driven wheels"""
    brake_force: float
    """N, total at full brake"""
    brake_front_share: float
    """[0, 1]"""
    handbrake_force: float
    """N, rear axle"""
    drag_constant: float
    """Kr, kg/m: drag = -Kr |v| v"""
    rolling_resistance: float
    """[0, 0.5]"""
    chassis_center_b: _Vec3
    """m, body frame: centre of the chassis contact box"""
    chassis_half_extents: _Vec3
    """m, body frame: half length, width, height of the box"""
    chassis_contact_frequency_hz: float
    """Hz, (0, 20]"""
    chassis_contact_damping_ratio: float
    """[0, 2]"""
    chassis_friction: float
    """[0, 3]: multiplier on Kf"""
    gravity_w: _Vec3
    """m/s^2, world frame"""
    readings_ground_plane: Literal['per_wheel', 'three_contact_plane', 'wheel_disc']
    """reading R1"""
    readings_damping_velocity: Literal['contact_point', 'body_linear']
    """reading R2"""
    readings_friction_limit: bool
    """reading R5 (physical half)"""
    readings_cornering_speed_floor: float
    """m/s, >= 0: low-speed floor of eq. (5)"""

    def __new__(cls, preset: str = "sedan", **fields: object) -> VehicleParams:
        """A preset with some fields replaced by keyword."""
    @staticmethod
    def sedan() -> VehicleParams: ...
    @staticmethod
    def suv() -> VehicleParams: ...
    @staticmethod
    def buggy() -> VehicleParams: ...
    @staticmethod
    def from_spec(
        *,
        mass: float = 1500.0,
        wheelbase: float = 2.825,
        track: float = 1.58,
        com_height: float = 0.55,
        zero_to_100_kmh_s: float = 8.0,
        top_speed_kmh: float = 210.0,
        max_lateral_g: float = 0.85,
        front_weight_fraction: float = 0.6,
        drive: Literal["front", "rear", "all"] = "front",
    ) -> VehicleParams:
        """Every coefficient from a spec sheet (kg, m, s, km/h, g). ValueError on a bad
        sheet, with the core's message (e.g. ``spec.top_speed_kmh``)."""
    @staticmethod
    def field_docs() -> list[tuple[str, str]]:
        """(name, unit and valid range) of every field."""
    def validate(self) -> None:
        """ValueError with the core's message naming the first bad field."""
    def copy(self) -> VehicleParams: ...
    def to_dict(self) -> dict[str, object]: ...
    def corner_masses(self) -> tuple[float, float, float, float]:
        """Mass on each wheel at rest on level ground (kg)."""
    def suspension_constants(self) -> list[tuple[float, float]]:
        """(Ks N/m, Kd N s/m) per wheel."""
    def wheelbase(self) -> float:
        """m."""
    def track(self) -> float:
        """m (front)."""

@final
class FrictionMap:
    """Palette indices on a grid: ``cells[j, i]`` (ny, nx) covers world
    [x0 + i c, x0 + (i+1) c] x [y0 + j c, y0 + (j+1) c] (m). ``palette``: surface names
    or Kf values, default the standard palette (0 asphalt, 1 wet_asphalt, 2 gravel,
    3 grass, 4 snow, 5 ice). Outside the grid the ``outside`` entry applies."""

    def __new__(
        cls,
        cells: _ArrayLike,
        cell_size: float,
        origin: tuple[float, float] = (0.0, 0.0),
        palette: Sequence[_SurfaceLike] | None = None,
        outside: int = 0,
    ) -> FrictionMap: ...
    @staticmethod
    def standard(nx: int, ny: int, cell_size: float, origin: tuple[float, float] = (0.0, 0.0)) -> FrictionMap:
        """Every cell asphalt over the standard palette."""
    def paint_rect(self, x0: float, y0: float, x1: float, y1: float, index: int) -> None:
        """Cells whose centre is in [x0, x1] x [y0, y1] (m) get palette ``index``."""
    def surface_at(self, x: float, y: float) -> tuple[str, float]:
        """(name, Kf) under (x, y) (m)."""
    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx)."""

@final
class Terrain:
    """The ground (the core's ``Terrain``): plane or heightfield, primitives, friction
    map. Immutable; ``with_*`` return a new terrain; batches share it."""

    SCENES: list[str]
    """Canonical scene names: flat, hills, slope15, ramp_jump, demo, overpass."""

    @staticmethod
    def flat(height: float = 0.0, surface: _SurfaceLike | None = None) -> Terrain:
        """Horizontal ground at ``height`` (m)."""
    @staticmethod
    def plane(normal: _Vec3, point: _Vec3 = (0.0, 0.0, 0.0), surface: _SurfaceLike | None = None) -> Terrain:
        """The plane through ``point`` (m) with upward ``normal`` (z > 0)."""
    @staticmethod
    def slope(angle: float, heading: float = 0.0, surface: _SurfaceLike | None = None) -> Terrain:
        """Rising ``angle`` (rad, [0, pi/2)) towards ``heading`` (rad from +x)."""
    @staticmethod
    def heightfield(
        heights: _ArrayLike,
        cell_size: float,
        origin: tuple[float, float] = (0.0, 0.0),
        friction: FrictionMap | _SurfaceLike | None = None,
    ) -> Terrain:
        """``heights`` (ny, nx) m, at least 2 x 2: sample [j, i] at world
        (origin[0] + i cell_size, origin[1] + j cell_size); no ground outside."""
    @staticmethod
    def mesh(
        vertices: _ArrayLike,
        triangles: _ArrayLike,
        thickness: float = 1.0,
        friction: FrictionMap | _SurfaceLike | None = None,
        surfaces: _ArrayLike | None = None,
        palette: list[_SurfaceLike] | None = None,
    ) -> Terrain:
        """A triangle mesh: ``vertices`` (V, 3) m, ``triangles`` (T, 3) vertex indices,
        counter-clockwise seen from the side the ground faces; solid ``thickness`` m
        behind each triangle. ``surfaces`` (T,) indices into ``palette`` give each
        triangle its own surface."""
    @staticmethod
    def from_obj(
        path: str | os.PathLike[str],
        up: Literal["z", "y"] = "z",
        scale: float = 1.0,
        offset: _Vec3 = (0.0, 0.0, 0.0),
        thickness: float = 1.0,
        materials: dict[str, str] | None = None,
        surface: _SurfaceLike | None = None,
    ) -> Terrain:
        """A triangle-mesh ground from a Wavefront OBJ file, as a scenario's
        ``[terrain.ground.mesh]`` reads it: ``up`` axis of the file, then ``scale`` and
        ``offset`` (m); ``materials`` maps ``usemtl`` names to surface names, other faces
        are on ``surface``. FileNotFoundError without the file, ValueError for the rest."""
    @staticmethod
    def hills(samples: int = 256, size: float = 512.0, amplitude: float = 2.0) -> Terrain:
        """Sine hills, ``samples``^2 over a square of side ``size`` (m) centred on the
        origin, about +-``amplitude`` (m)."""
    @staticmethod
    def scene(name: str) -> Terrain:
        """A canonical scene (``Terrain.SCENES``)."""
    def with_ramp(
        self, start: _Vec3, heading: float, length: float, width: float, height: float,
        surface: _SurfaceLike | None = None,
    ) -> Terrain:
        """Plus a ramp: low edge centred on ``start`` (m), climbing ``height`` (m) over
        ``length`` (m) towards ``heading`` (rad), ``width`` (m) across."""
    def with_box(
        self, center: _Vec3, half_extents: _Vec3, yaw: float = 0.0,
        rotation: tuple[float, float, float, float] | None = None,
        surface: _SurfaceLike | None = None,
    ) -> Terrain:
        """Plus a box (m), turned by ``yaw`` (rad) or ``rotation`` [x, y, z, w]."""
    def with_surface(self, surface: _SurfaceLike) -> Terrain: ...
    def with_friction_map(self, friction_map: FrictionMap) -> Terrain: ...
    def height_at(self, x: float, y: float) -> float | None:
        """Top surface height (m) under (x, y), None where there is no ground."""
    def sample(self, x: float, y: float) -> tuple[float, _Vec3, float] | None:
        """(height m, unit normal, Kf) under (x, y), or None."""
    def raycast(self, origin: _Vec3, direction: _Vec3, max_distance: float) -> tuple[float, _Vec3, _Vec3, float] | None:
        """(distance m, point m, unit normal, Kf) of the first ground or primitive the
        ray from ``origin`` (m, world) along ``direction`` (any length > 1e-9) meets
        within ``max_distance`` (m, (0, 1e4]); distance 0 when ``origin`` is inside a
        solid; None when it meets nothing. ValueError for bad arguments."""
    def heights_at(self, xy: _ArrayLike, out: _F64 | None = None) -> _F64:
        """``xy`` (M, 2) m -> heights (M,) m, NaN where there is no ground."""
    @property
    def kind(self) -> Literal["plane", "heightfield", "mesh", "none"]: ...
    @property
    def extent(self) -> tuple[float, float, float, float] | None:
        """(x_min, y_min, x_max, y_max) m of a heightfield or a mesh; None for a plane."""
    @property
    def primitive_count(self) -> int: ...
    def to_bytes(self) -> bytes:
        """Versioned, checksummed bytes (every number as its IEEE-754 bits); pickling
        uses them."""
    @staticmethod
    def from_bytes(data: bytes) -> Terrain:
        """The terrain of ``to_bytes``; ValueError for cut, changed or foreign bytes."""

@final
class Batch:
    """N vehicles on one terrain stepped in one native call (GIL released); bit-identical
    to single cars for any thread count. Rows 0..N in insertion order; removal moves the
    last row into the gap. Readers return new (N, width) arrays or fill ``out=``."""

    FIELDS: list[tuple[str, int, str]]
    """(name, width, unit) of every field ``field()`` reads."""
    dt: float
    """Default step of ``step`` (s), [MIN_TIME_STEP, MAX_TIME_STEP]."""
    threads: int
    """Threads ``step`` uses (set 0 for one per core)."""
    vehicle_contact: bool
    """Cars' chassis boxes collide with each other (off for a new batch); any thread
    count gives the same bits, and ``step(n)`` then steps all cars one step at a time."""
    wheel_vectors: bool
    """Keep each wheel's world vectors of the last step (contact point, normal, tyre
    force; default True). Off saves 320 B per vehicle and changes no field or trajectory;
    ``state_hash`` and snapshots then see NaN in those vectors. Turned back on, the tyre
    forces return with the next step, a contact point and normal when the wheel next
    touches the ground."""

    def __new__(cls, terrain: Terrain, threads: int = 1, dt: float = 1.0 / 240.0) -> Batch: ...
    def __len__(self) -> int: ...
    @property
    def terrain(self) -> Terrain:
        """The ``Terrain`` object the batch was made on (the same object; a pickle
        holding it and the batch stores it once)."""
    @property
    def model_count(self) -> int: ...
    def add_model(self, params: VehicleParams) -> int:
        """Validates and adds a shared model; returns its index. ValueError naming the
        bad field."""
    def model_params(self, model: int) -> VehicleParams: ...
    def set_model_params(self, model: int, params: VehicleParams) -> None:
        """Replaces a model's parameters (ValueError naming the bad field); its vehicles
        keep their states."""
    def set_models(self, model: int, rows: _ArrayLike | None = None) -> None:
        """Puts rows (default all) on ``model``, states kept (domain randomisation)."""
    def add(self, model: int = 0, x: float = 0.0, y: float = 0.0, yaw: float = 0.0,
            lift: float = 0.0, speed: float = 0.0) -> int:
        """A vehicle at rest on the ground below (x, y) (m) facing ``yaw`` (rad), raised
        ``lift`` (m), moving ``speed`` (m/s) along its heading. Returns its id."""
    def add_many(self, model: int, poses: _ArrayLike, speeds: _ArrayLike | None = None) -> npt.NDArray[np.uint64]:
        """``poses`` (M, 4) [x m, y m, yaw rad, lift m], ``speeds`` (M,) m/s -> ids (M,)."""
    def remove(self, id: int) -> None:
        """KeyError for a stale id."""
    def contains(self, id: int) -> bool: ...
    def row(self, id: int) -> int: ...
    def ids(self) -> npt.NDArray[np.uint64]:
        """(N,) ids in row order."""
    def models_of(self) -> npt.NDArray[np.int64]:
        """(N,) model index per row."""
    def reset(
        self,
        rows: _ArrayLike,
        poses: _ArrayLike,
        speeds: _ArrayLike | None = None,
        below: _ArrayLike | None = None,
    ) -> None:
        """Rows (K,) back to rest on the ground at ``poses`` (K, 4) [x, y, yaw, lift],
        moving ``speeds`` (K,) m/s; controls released. ``below`` (K,) m: on the first
        ground below each height instead of the topmost."""
    def set_poses(self, positions: _ArrayLike, quaternions: _ArrayLike, rows: _ArrayLike | None = None) -> None:
        """``positions`` (K, 3) m, ``quaternions`` (K, 4) [x, y, z, w] (normalised)."""
    def set_velocities(self, velocities: _ArrayLike, angular_velocities: _ArrayLike | None = None,
                       rows: _ArrayLike | None = None) -> None:
        """(K, 3) m/s and (K, 3) rad/s, world frame."""
    def set_controls(self, controls: _ArrayLike, handbrake: _ArrayLike | None = None,
                     reverse: _ArrayLike | None = None) -> None:
        """``controls`` (N, 3) [throttle 0..1, brake 0..1, steer -1..1 (+ = left)] or
        (3,); ``handbrake`` (N,) 0..1 (released if None); ``reverse`` (N,) bool (kept if
        None). Clamped; NaN -> ValueError naming row and control, nothing changed."""
    def controls(self, out: _F64 | None = None) -> _F64:
        """(N, 4) [throttle, brake, steer, handbrake]."""
    def reverse_gears(self) -> npt.NDArray[np.bool_]:
        """(N,)."""
    def step(self, n: int = 1, dt: float | None = None) -> None:
        """``n`` steps of ``dt`` s (default ``self.dt``) for every vehicle."""
    def rangefinders(self, origins_b: _ArrayLike, directions_b: _ArrayLike, range: float,
                     out: _F64 | None = None, vehicles: bool = False) -> _F64:
        """(N, K) m: for each car, the distance from ``origins_b[k]`` (m, body frame) along
        ``directions_b[k]`` (body frame, any length > 1e-9), both (K, 3), to the first
        ground or primitive within ``range`` (m, (0, 1e4]); ``inf`` where there is none,
        0 where the origin is inside one. ``vehicles=True``: the other cars' chassis
        boxes too (a car's own is not seen)."""
    def positions(self, out: _F64 | None = None) -> _F64:
        """(N, 3) m, world: centre of mass."""
    def quaternions(self, out: _F64 | None = None) -> _F64:
        """(N, 4) [x, y, z, w] body to world."""
    def velocities(self, out: _F64 | None = None) -> _F64:
        """(N, 3) m/s, world."""
    def angular_velocities(self, out: _F64 | None = None) -> _F64:
        """(N, 3) rad/s, world."""
    def wheel_contacts(self, out: _F64 | None = None) -> _F64:
        """(N, 4) 1.0 touching / 0.0."""
    def wheel_loads(self, out: _F64 | None = None) -> _F64:
        """(N, 4) N."""
    def wheel_compressions(self, out: _F64 | None = None) -> _F64:
        """(N, 4) m: suspension travel (spring compression d)."""
    def wheel_suspension_lengths(self, out: _F64 | None = None) -> _F64:
        """(N, 4) m: mount to wheel centre."""
    def wheel_spin_angles(self, out: _F64 | None = None) -> _F64:
        """(N, 4) rad in [-pi, pi)."""
    def wheel_spin_rates(self, out: _F64 | None = None) -> _F64:
        """(N, 4) rad/s."""
    def field(self, name: str, out: _F64 | None = None) -> _F64:
        """Any field of ``FIELDS``: (N, width), or (N,) for width 1."""
    def read_fields(
        self,
        names: str | Sequence[str],
        out: _F64 | None = None,
        rows: Sequence[int] | npt.NDArray[np.integer] | None = None,
    ) -> _F64:
        """Several fields of ``FIELDS`` side by side in one call: (N, sum of widths),
        row r holding vehicle r's ``names[0]``, then ``names[1]``, ... ``rows=``: only
        those rows, (K, sum of widths) in their order (IndexError out of range). A bare
        string reads as one name."""
    def state_hash(self, row: int) -> int:
        """Bit-exact hash of the row's whole state (golden tests)."""
    def reserve_contact_pairs(self, pairs: int) -> None:
        """Room for at least ``pairs`` (0-800000) overlapping pairs of cars in one step
        of vehicle contact, so no step finding up to that many allocates."""
    def vehicle_contact_points(self, out: _F64 | None = None) -> _F64:
        """(N,) contact points each car shared with other cars in the last step (0 = none)."""
    def vehicle_contact_pairs(self) -> dict[str, npt.NDArray[np.generic]]:
        """The P pairs of cars that touched during the last ``step`` call: ``a``, ``b``
        (uint64 ids), ``row_a`` < ``row_b`` (int64 rows), ``steps`` and ``points``
        (int64), ``impulse`` (P, 3: on ``a`` from ``b`` over the call, N s, world), and
        of the step they closed fastest in ``normal`` (P, 3: along which ``b`` pushes
        ``a``), ``point`` (P, 3: the points' mean, m), ``depth`` (m, negative for a gap
        closed within the step) and ``approach_speed`` (m/s, closing along the normal)."""
    def bytes_per_vehicle(self) -> int:
        """Bytes stored per vehicle: 796, or 476 with ``wheel_vectors`` off."""
    def snapshot(self) -> bytes:
        """The whole batch (models, ids, controls, full states; the terrain by its
        fingerprint), versioned and checksummed. Pickling uses it."""
    def restore(self, data: bytes) -> None:
        """Back to ``snapshot`` bit for bit; ValueError for bad bytes or another
        terrain, nothing changed."""
    def vehicle_to_bytes(self, row: int) -> bytes:
        """Row ``row`` as a vehicle snapshot (``Vehicle.to_bytes``; the core and the C
        ABI read it)."""
    def add_from_bytes(self, data: bytes) -> int:
        """Adds the vehicle of a vehicle snapshot (state, controls; an equal model is
        reused); returns its id. ValueError for bad bytes."""
    @staticmethod
    def from_vehicle_bytes(terrain: Terrain, data: bytes, threads: int = 1) -> Batch:
        """A batch of one on ``terrain`` from a vehicle snapshot, ``dt`` its clock's step."""

@final
class Scenario:
    """A scenario file parsed, checked and built (``load_scenario``)."""

    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def duration(self) -> float:
        """s."""
    @property
    def dt(self) -> float:
        """s."""
    @property
    def steps(self) -> int: ...
    @property
    def terrain(self) -> Terrain: ...
    @property
    def extent(self) -> tuple[float, float, float, float] | None: ...
    def vehicles(self) -> list[dict[str, object]]:
        """name, params (VehicleParams), start (x, y, yaw, lift), speed, driver."""
    def batch(self, threads: int = 1) -> Batch:
        """Its vehicles in a Batch (row i = vehicle i), drivers not attached."""
    def run(self) -> list[dict[str, object]]:
        """Runs it like ``rollcage run``: per vehicle name, summary (dict), t (M,),
        position_w (M, 3), velocity_w (M, 3), rotation_wb (M, 4), controls (M, 4)."""

def load_scenario(source: str) -> Scenario:
    """A TOML scenario file by path, or a built-in scenario by name. ValueError with
    file:line:column and field on a bad file."""
def builtin_scenarios() -> list[str]: ...
def canonical_runs() -> list[dict[str, object]]:
    """name, scene, preset, spawn (x, y, yaw, lift), initial_speed, dt, steps."""
def canonical_controls(name: str) -> _F64:
    """(steps, 5) [throttle, brake, steer, handbrake, reverse] per step."""
def run_canonical(name: str, threads: int = 1) -> int:
    """The canonical run through a Batch; the final state's bit hash."""
def native_canonical_hash(name: str) -> int:
    """The canonical run by the core alone; the final state's bit hash."""
@final
class DriveTaskCore:
    """The Drive task's buffers (``envs.DriveTask``), checked once and then read and
    written in place: state (N, 25), waypoints (N, W, 2), target (N,) int64, target_xy
    (N, 2), steps (N,) int64, prev_dist (N,), reward (N,), terminated and truncated
    (N,) bool, obs (N, 16) float32, all C-contiguous, writeable and disjoint (else
    ValueError; a wrong dtype TypeError). Internal to ``rollcage.envs``."""

    STATE_FIELDS: ClassVar[list[str]]
    def __new__(
        cls,
        state: _F64,
        waypoints: _F64,
        target: npt.NDArray[np.int64],
        target_xy: _F64,
        steps: npt.NDArray[np.int64],
        prev_dist: _F64,
        reward: _F64,
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        obs: npt.NDArray[np.float32],
        reach_radius: float,
        waypoint_bonus: float,
        rollover_penalty: float,
        max_steps: int,
        half_map: float,
        tilt_limit_cos: float,
    ) -> DriveTaskCore: ...
    def read(self, batch: Batch) -> None:
        """The batch's state into ``state``."""
    def step(self, batch: Batch, actions: _ArrayLike, substeps: int) -> None:
        """Controls, ``substeps`` physics steps, then the state read, reward, flags and
        observations of every row in one pass over the batch's threads
        (``envs.DriveTask.step``)."""
    def read_rows(self, batch: Batch, rows: Sequence[int] | npt.NDArray[np.int64]) -> None:
        """The state, distance to the target (``prev_dist``) and observation of
        ``rows`` only, after a reset of those rows (IndexError for a row out of range,
        and nothing changes)."""
    def observe(self) -> None:
        """Observations into ``obs`` from the state last read (``envs.DriveTask.observe``)."""
