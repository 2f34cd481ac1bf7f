// The rollcage C ABI seen from JS: the wasm build's exports, with state read through
// typed-array views of wasm memory. Layouts mirror crates/rollcage-ffi/src/lib.rs (see
// docs/ffi.md); every struct call passes its size, so a drift fails loudly at once.
// Runs in the browser and under Node (no DOM use here).

export const ABI_VERSION = 2;
/** Doubles per vehicle from writePoses: body pos(3) quat(4), then 4 wheels x 7. */
export const POSE_DOUBLES = 35;

export const Status = [
  'OK', 'NULL_POINTER', 'INVALID_HANDLE', 'WRONG_SIZE', 'INVALID_ARGUMENT',
  'INVALID_PARAMS', 'UNKNOWN_NAME', 'BUFFER_TOO_SMALL', 'INDEX_OUT_OF_RANGE',
  'TOO_MANY_WORLDS', 'INTERNAL', 'INVALID_SNAPSHOT',
] as const;

/** Offsets (in doubles) of RcWheelState fields. */
export const WHEEL = {
  in_contact: 0, compression: 1, suspension_length: 2, load: 3, contact_point: 4,
  contact_normal: 7, surface_friction: 10, tyre_force: 11, friction_used: 14,
  slip_angle: 15, steer_angle: 16, spin_angle: 17, spin_rate: 18, size: 19,
} as const;

/** Offsets (in doubles) of RcVehicleState fields; wheel k starts at wheels + k * WHEEL.size. */
export const STATE = {
  position: 0, rotation: 3, velocity: 7, angular_velocity: 10, yaw: 13, pitch: 14,
  roll: 15, speed: 16, forward_speed: 17, tilt: 18, airborne_time: 19, time: 20,
  chassis_contacts: 21, wheels: 22, size: 22 + 4 * WHEEL.size,
} as const;

/** Offsets (in doubles) of RcParams' double fields, then (in uint32s from U32_BASE) its enums. */
export const PARAM = {
  mass: 0, inertia: 1, wheel_mounts: 10, wheel_radius: 22, suspension_rest_length: 23,
  suspension_travel: 24, suspension_frequency_hz: 25, suspension_damping_ratio: 26,
  suspension_stiffness: 27, suspension_damping: 28, max_steer_angle: 29,
  cornering_constant: 30, tyre_grip: 31, drive_force: 32, brake_force: 33,
  brake_front_share: 34, handbrake_force: 35, drag_constant: 36, rolling_resistance: 37,
  chassis_center: 38, chassis_half_extents: 41, chassis_contact_frequency_hz: 44,
  chassis_contact_damping_ratio: 45, chassis_friction: 46, gravity: 47, ackermann: 50,
  cornering_speed_floor: 51, anti_roll_stiffness_front: 52,
  anti_roll_stiffness_rear: 53, doubles: 54,
} as const;
export const PARAM_U32 = {
  spring_mode: 0, drive: 1, ground_plane: 2, damping_velocity: 3, friction_limit: 4,
  reserved: 5, count: 6,
} as const;
const PARAMS_SIZE = PARAM.doubles * 8 + PARAM_U32.count * 4;
const CONTROLS_SIZE = 5 * 8;
const GRID_SIZE = 5 * 8 + 4 * 4;
const SURFACE_SIZE = 8 + 32;
/** sizeof(RcSurfaceMap): 3 doubles and 3 u32, padded to 8. */
const SURFACE_MAP_SIZE = 3 * 8 + 3 * 4 + 4;
const PRIMITIVE_SIZE = 12 * 8;

export interface Controls {
  throttle: number; brake: number; steer: number; handbrake: number; reverse: boolean;
}

/** A copy of RcParams: doubles and enums, edited by field offset. */
export class Params {
  constructor(public f64: Float64Array, public u32: Uint32Array) {}
  clone(): Params { return new Params(this.f64.slice(), this.u32.slice()); }
  get(field: keyof typeof PARAM): number { return this.f64[PARAM[field]]; }
  set(field: keyof typeof PARAM, v: number): void { this.f64[PARAM[field]] = v; }
}

export interface TerrainData {
  kind: number; nx: number; ny: number; cellSize: number; origin: [number, number];
  minHeight: number; maxHeight: number;
  heights: Float64Array; surfaces: Uint8Array;
  palette: { name: string; friction: number }[];
  primitives: { kind: 'box' | 'ramp'; position: number[]; rotation: number[]; size: number[]; friction: number }[];
  /** A mesh world's triangles (kind RC_GROUND_MESH): x, y, z per vertex, 3 indices each. */
  mesh?: { vertices: Float64Array; indices: Uint32Array; surfaces: Uint8Array };
}

/** `RcTerrainGrid::kind` of a triangle-mesh ground. */
export const GROUND_MESH = 3;
/** `RcParams::ground_plane` (R1): a cast along each suspension axis (the project's). */
export const GROUND_PER_WHEEL = 0;
/** `RcParams::ground_plane` (R1): each wheel a disc whose rim meets the ground. */
export const GROUND_WHEEL_DISC = 2;

/** What `rollcage view FILE` writes (crates/rollcage-cli/src/viewer_export.rs). */
export interface ScenarioFile {
  format: string; version: number; name: string;
  terrain: {
    origin: [number, number]; cell_size: number; nx: number; ny: number;
    /** Base64 of the nx * ny little-endian f64 heights and u8 palette indices
     * (row-major, x fastest); version 1 wrote JSON arrays. */
    heights: string; surfaces: string; palette: { name: string; friction: number }[];
    primitives: { kind: number; position: number[]; rotation: number[]; size: number[]; friction: number }[];
    /** A triangle-mesh ground (then the grid is empty and the palette its one surface). */
    mesh?: { vertices: number[]; indices: number[]; thickness: number; surfaces?: number[] };
    /** Friction patches on a mesh without surfaces of its own (rc_world_set_surface_map):
     * cell (i, j) is `cells[j * nx + i]`, an index into `palette`; `outside` off the grid. */
    surface_map?: { origin: [number, number]; cell_size: number; nx: number; ny: number; cells: number[]; outside: number };
  };
  vehicles: { name: string; start: [number, number, number, number]; speed: number; params_f64: number[]; params_u32: number[] }[];
  /** Whether the cars collide (the scenario's `vehicle_contact`); absent in older files. */
  vehicle_contact?: boolean;
}
export const SCENARIO_FORMAT = 'rollcage-viewer-scenario';
export const SCENARIO_VERSION = 2;

/** The bytes of a base64 string (`atob`). */
function bytesOf(data: string): Uint8Array {
  const raw = atob(data);
  const out = new Uint8Array(raw.length);
  for (let k = 0; k < raw.length; k++) out[k] = raw.charCodeAt(k);
  return out;
}

type Exports = Record<string, any> & { memory: WebAssembly.Memory };

export class RollcageError extends Error {
  constructor(public status: string, message: string) { super(`${status}: ${message}`); }
}

/** The loaded wasm module. */
export class Sim {
  private scratch: number;
  private static SCRATCH = 4096;

  private constructor(public ex: Exports) {
    if (ex.rc_abi_version() !== ABI_VERSION) {
      throw new Error(`wasm ABI ${ex.rc_abi_version()}, viewer expects ${ABI_VERSION}`);
    }
    this.scratch = ex.rc_alloc(Sim.SCRATCH);
  }

  static async load(bytes: BufferSource): Promise<Sim> {
    const { instance } = await WebAssembly.instantiate(bytes, {});
    return new Sim(instance.exports as unknown as Exports);
  }

  get buffer(): ArrayBuffer { return this.ex.memory.buffer; }

  /** Throws with rc_last_error_message unless `status` is OK. */
  check(status: number, what: string): void {
    if (status === 0) return;
    throw new RollcageError(Status[status] ?? String(status), `${what}: ${this.cstr(this.ex.rc_last_error_message())}`);
  }

  cstr(ptr: number): string {
    const bytes = new Uint8Array(this.buffer, ptr);
    let n = 0;
    while (bytes[n] !== 0) n++;
    return new TextDecoder().decode(bytes.subarray(0, n));
  }

  /** Writes a UTF-8 string into the scratch area; returns [ptr, len]. */
  private str(s: string, at = 2048): [number, number] {
    const b = new TextEncoder().encode(s);
    if (b.length > 1024) throw new Error('string too long');
    new Uint8Array(this.buffer, this.scratch + at, b.length).set(b);
    return [this.scratch + at, b.length];
  }

  get scratchPtr(): number { return this.scratch; }

  sceneNames(): string[] {
    return Array.from({ length: this.ex.rc_scene_count() }, (_, i) => this.cstr(this.ex.rc_scene_name(i)));
  }

  presetNames(): string[] {
    return Array.from({ length: this.ex.rc_preset_count() }, (_, i) => this.cstr(this.ex.rc_preset_name(i)));
  }

  preset(name: string): Params {
    const [p, n] = this.str(name);
    this.check(this.ex.rc_params_preset(p, n, this.scratch, PARAMS_SIZE), `preset ${name}`);
    return this.readParams(this.scratch);
  }

  /** The paper-literal readings (paper = true) or the project's, applied to a copy. */
  withReadings(params: Params, paper: boolean): Params {
    this.writeParams(params, this.scratch);
    this.check(this.ex.rc_params_set_paper_readings(this.scratch, PARAMS_SIZE, paper ? 1 : 0), 'readings');
    return this.readParams(this.scratch);
  }

  /** Whether `params` are on the paper-literal readings (R1, R2, R5 and the cornering
   * speed floor all as `withReadings(params, true)` sets them). */
  hasPaperReadings(params: Params): boolean {
    const q = this.withReadings(params, true);
    return [PARAM_U32.ground_plane, PARAM_U32.damping_velocity, PARAM_U32.friction_limit].every((k) => q.u32[k] === params.u32[k]) &&
      q.f64[PARAM.cornering_speed_floor] === params.f64[PARAM.cornering_speed_floor];
  }

  readParams(ptr: number): Params {
    const f = new Float64Array(this.buffer, ptr, PARAM.doubles).slice();
    const u = new Uint32Array(this.buffer, ptr + PARAM.doubles * 8, PARAM_U32.count).slice();
    return new Params(f, u);
  }

  writeParams(p: Params, ptr: number): void {
    new Float64Array(this.buffer, ptr, PARAM.doubles).set(p.f64);
    new Uint32Array(this.buffer, ptr + PARAM.doubles * 8, PARAM_U32.count).set(p.u32);
  }

  /** Parameters from the `RcParams` memory image a scenario file carries. */
  paramsFromWords(f64: number[], u32: number[]): Params {
    if (f64.length !== PARAM.doubles || u32.length !== PARAM_U32.count) {
      throw new Error(`scenario parameters: ${f64.length} + ${u32.length} words, ${PARAM.doubles} + ${PARAM_U32.count} expected`);
    }
    return new Params(Float64Array.from(f64), Uint32Array.from(u32));
  }

  /** Writes a scenario terrain's palette as RcSurfaces at `pa` and its primitives as
   * RcPrimitives at `pr` (each allocated to fit). */
  private writeSurfacesAndPrimitives(t: ScenarioFile['terrain'], pa: number, pr: number): void {
    t.palette.forEach((s, i) => {
      const at = pa + i * SURFACE_SIZE;
      new Float64Array(this.buffer, at, 1)[0] = s.friction;
      new Uint8Array(this.buffer, at + 8, 32).set(new TextEncoder().encode(s.name).subarray(0, 31));
    });
    t.primitives.forEach((q, i) => {
      new Float64Array(this.buffer, pr + i * PRIMITIVE_SIZE, 12).set([q.kind, ...q.position, ...q.rotation, ...q.size, q.friction]);
    });
  }

  /** A world on a scenario file's triangle mesh (rc_world_create_mesh), no vehicles yet. */
  private createMeshWorld(file: ScenarioFile): World {
    const t = file.terrain, m = t.mesh!, ex = this.ex;
    const nq = t.primitives.length;
    const np = t.palette.length, nt = m.indices.length / 3, own = m.surfaces !== undefined;
    const bytes = [m.vertices.length * 8, m.indices.length * 4, own ? nt : 0, np * SURFACE_SIZE, nq * PRIMITIVE_SIZE];
    const [vp, ip, tp, pa, pr] = bytes.map((b) => (b > 0 ? ex.rc_alloc(b) : 0));
    try {
      new Float64Array(this.buffer, vp, m.vertices.length).set(m.vertices);
      new Uint32Array(this.buffer, ip, m.indices.length).set(m.indices);
      if (own) new Uint8Array(this.buffer, tp, nt).set(m.surfaces!);
      this.writeSurfacesAndPrimitives(t, pa, pr);
      const out = this.scratch;
      this.check(ex.rc_world_create_mesh(vp, m.vertices.length, ip, m.indices.length, m.thickness, tp, pa, np, SURFACE_SIZE, pr, nq, PRIMITIVE_SIZE, out), `scenario ${file.name}`);
      const world = new World(this, new Uint32Array(this.buffer, out, 1)[0]);
      if (t.surface_map) {
        try {
          this.setSurfaceMap(world.handle, t.surface_map, pa, np);
        } catch (e) {
          world.destroy();
          throw e;
        }
      }
      return world;
    } finally {
      [vp, ip, tp, pa, pr].forEach((p, i) => { if (p) ex.rc_free(p, bytes[i]); });
    }
  }

  /** Friction patches on a new world's ground (rc_world_set_surface_map), over the
   * `count` surfaces already written at `palette`. */
  private setSurfaceMap(handle: number, map: NonNullable<ScenarioFile['terrain']['surface_map']>, palette: number, count: number): void {
    const ex = this.ex, n = map.nx * map.ny;
    const g = ex.rc_alloc(SURFACE_MAP_SIZE), cells = n > 0 ? ex.rc_alloc(n) : 0;
    try {
      new Float64Array(this.buffer, g, 3).set([map.origin[0], map.origin[1], map.cell_size]);
      new Uint32Array(this.buffer, g + 24, 3).set([map.nx, map.ny, map.outside]);
      if (n > 0) new Uint8Array(this.buffer, cells, n).set(map.cells);
      this.check(ex.rc_world_set_surface_map(handle, g, SURFACE_MAP_SIZE, cells, n, palette, count, SURFACE_SIZE), 'surface map');
    } finally {
      ex.rc_free(g, SURFACE_MAP_SIZE);
      if (cells) ex.rc_free(cells, n);
    }
  }

  /** A world on a scenario file's terrain (rc_world_create_heightfield), no vehicles yet. */
  createScenarioWorld(file: ScenarioFile): World {
    if (file.format !== SCENARIO_FORMAT || file.version !== SCENARIO_VERSION) {
      throw new Error(`not a viewer scenario of version ${SCENARIO_VERSION} (format ${file.format}, version ${file.version}): write it again with \`rollcage view FILE\``);
    }
    if (file.terrain.mesh) return this.createMeshWorld(file);
    const t = file.terrain, ex = this.ex, n = t.nx * t.ny;
    const np = t.palette.length, nq = t.primitives.length;
    const bytes = [GRID_SIZE, n * 8, n, np * SURFACE_SIZE, nq * PRIMITIVE_SIZE];
    const [g, h, su, pa, pr] = bytes.map((b) => (b > 0 ? ex.rc_alloc(b) : 0));
    try {
      new Float64Array(this.buffer, g, 5).set([t.origin[0], t.origin[1], t.cell_size, 0, 0]);
      new Uint32Array(this.buffer, g + 40, 4).set([t.nx, t.ny, 0, 0]);
      // Copied as bytes: a little-endian f64's bytes are wasm memory's f64.
      const heights = bytesOf(t.heights), surfaces = bytesOf(t.surfaces);
      if (heights.length !== n * 8 || surfaces.length !== n) {
        throw new Error(`scenario ${file.name}: ${heights.length / 8} heights and ${surfaces.length} surfaces for a ${t.nx} x ${t.ny} grid`);
      }
      new Uint8Array(this.buffer, h, n * 8).set(heights);
      new Uint8Array(this.buffer, su, n).set(surfaces);
      this.writeSurfacesAndPrimitives(t, pa, pr);
      const out = this.scratch;
      this.check(ex.rc_world_create_heightfield(g, GRID_SIZE, h, n, su, pa, np, SURFACE_SIZE, pr, nq, PRIMITIVE_SIZE, out), `scenario ${file.name}`);
      return new World(this, new Uint32Array(this.buffer, out, 1)[0]);
    } finally {
      [g, h, su, pa, pr].forEach((p, i) => { if (p) ex.rc_free(p, bytes[i]); });
    }
  }

  createWorld(scene: string): World {
    const [p, n] = this.str(scene);
    this.check(this.ex.rc_world_create(p, n, this.scratch), `scene ${scene}`);
    const handle = new Uint32Array(this.buffer, this.scratch, 1)[0];
    return new World(this, handle);
  }
}

/** One world: a scene, its vehicle models (0 = the default one), its vehicles. */
/** Bytes of an `RcVehicleContactPair`: four u32 (a, b, steps, points), then impulse,
 * normal and point (3 doubles each), depth and approach speed. */
const CONTACT_PAIR_SIZE = 16 + 11 * 8;

/** A pair of cars that touched during the last stepping call (`rc_world_vehicle_contact_pairs`). */
export interface ContactPair {
  a: number; b: number; steps: number; points: number;
  /** Impulse on `a` from `b` over those steps (N s, world). */
  impulse: [number, number, number];
  /** Closing speed along the normal in the step they closed fastest in (m/s). */
  approachSpeed: number;
  /** Deepest overlap at that step's start (m; negative: a gap closed within it). */
  depth: number;
}

export class World {
  private poseBuf = 0;
  private poseCap = 0;
  private pairBuf = 0;
  private pairCap = 0;
  private poseView: Float64Array | null = null;
  private stateBuf: number;
  private stateView: Float64Array | null = null;

  constructor(private sim: Sim, public handle: number) {
    this.stateBuf = sim.ex.rc_alloc(STATE.size * 8);
  }

  private get ex(): Exports { return this.sim.ex; }

  destroy(): void {
    this.sim.check(this.ex.rc_world_destroy(this.handle), 'destroy');
    if (this.poseBuf) this.ex.rc_free(this.poseBuf, this.poseCap * 8);
    if (this.pairBuf) this.ex.rc_free(this.pairBuf, this.pairCap * CONTACT_PAIR_SIZE);
    this.ex.rc_free(this.stateBuf, STATE.size * 8);
  }

  /** Who hit whom during the last call that stepped: a count query, then the pairs. */
  contactPairs(): ContactPair[] {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_vehicle_contact_pairs(this.handle, p, 0, 0, 0), 'contact pair count');
    const n = new Uint32Array(this.sim.buffer, p, 1)[0];
    if (n === 0) return [];
    if (n > this.pairCap) {
      if (this.pairBuf) this.ex.rc_free(this.pairBuf, this.pairCap * CONTACT_PAIR_SIZE);
      this.pairCap = Math.max(n, 2 * this.pairCap, 16);
      this.pairBuf = this.ex.rc_alloc(this.pairCap * CONTACT_PAIR_SIZE);
    }
    this.sim.check(this.ex.rc_world_vehicle_contact_pairs(this.handle, p, this.pairBuf, CONTACT_PAIR_SIZE, this.pairCap), 'contact pairs');
    const out: ContactPair[] = [];
    for (let k = 0; k < n; k++) {
      const at = this.pairBuf + k * CONTACT_PAIR_SIZE;
      const u = new Uint32Array(this.sim.buffer, at, 4);
      const f = new Float64Array(this.sim.buffer, at + 16, 11);
      out.push({ a: u[0], b: u[1], steps: u[2], points: u[3], impulse: [f[0], f[1], f[2]], depth: f[9], approachSpeed: f[10] });
    }
    return out;
  }

  vehicleCount(): number {
    this.sim.check(this.ex.rc_world_vehicle_count(this.handle, this.sim.scratchPtr), 'count');
    return new Uint32Array(this.sim.buffer, this.sim.scratchPtr, 1)[0];
  }

  setVehicleCount(n: number): void {
    this.sim.check(this.ex.rc_world_set_vehicle_count(this.handle, n), 'set count');
  }

  place(i: number, x: number, y: number, yaw: number, lift = 0): void {
    this.sim.check(this.ex.rc_vehicle_place(this.handle, i, x, y, yaw, lift), 'place');
  }

  /** Puts car `i` at rest on the first ground below height `z` (rc_vehicle_place_below):
   * the road under a mesh deck rather than the deck, when `z` is under it. */
  placeBelow(i: number, x: number, y: number, z: number, yaw: number, lift = 0): void {
    this.sim.check(this.ex.rc_vehicle_place_below(this.handle, i, x, y, z, yaw, lift), 'place below');
  }

  setControls(i: number, c: Controls): void {
    const p = this.sim.scratchPtr;
    new Float64Array(this.sim.buffer, p, 5).set([c.throttle, c.brake, c.steer, c.handbrake, c.reverse ? 1 : 0]);
    this.sim.check(this.ex.rc_vehicle_set_controls(this.handle, i, p, CONTROLS_SIZE), 'controls');
  }

  setAutopilot(first: number, count: number, pathXY: ArrayLike<number>, speed: number): void {
    const bytes = pathXY.length * 8;
    const p = this.ex.rc_alloc(bytes);
    new Float64Array(this.sim.buffer, p, pathXY.length).set(pathXY);
    const s = this.ex.rc_world_set_autopilot(this.handle, first, count, p, pathXY.length / 2, speed);
    this.ex.rc_free(p, bytes);
    this.sim.check(s, 'autopilot');
  }

  params(): Params {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_get_params(this.handle, p, PARAMS_SIZE), 'get params');
    return this.sim.readParams(p);
  }

  /** Rebuilds the model; vehicle states are kept. Throws (and changes nothing) if invalid. */
  setParams(params: Params): void {
    const p = this.sim.scratchPtr;
    this.sim.writeParams(params, p);
    this.sim.check(this.ex.rc_world_set_params(this.handle, p, PARAMS_SIZE), 'set params');
  }

  /** The parameters model `model` runs (0 is `params()`'s). */
  modelParams(model: number): Params {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_get_model_params(this.handle, model, p, PARAMS_SIZE), 'get model params');
    return this.sim.readParams(p);
  }

  /** Rebuilds model `model` (0 is `setParams`'s); its cars keep their states. Throws
   * (and changes nothing) if invalid. */
  setModelParams(model: number, params: Params): void {
    const p = this.sim.scratchPtr;
    this.sim.writeParams(params, p);
    this.sim.check(this.ex.rc_world_set_model_params(this.handle, model, p, PARAMS_SIZE), 'set model params');
  }

  /** Adds a model from `params` for a mixed fleet; returns its index (1, 2, ...). */
  addModel(params: Params): number {
    const p = this.sim.scratchPtr;
    this.sim.writeParams(params, p);
    const out = p + PARAMS_SIZE;
    this.sim.check(this.ex.rc_world_add_model(this.handle, p, PARAMS_SIZE, out), 'add model');
    return new Uint32Array(this.sim.buffer, out, 1)[0];
  }

  /** Puts car `i` on model `model` (0 = the default, `setParams`'s); its state is kept. */
  setVehicleModel(i: number, model: number): void {
    this.sim.check(this.ex.rc_vehicle_set_model(this.handle, i, model), 'set model');
  }

  /** The model car `i` is on. */
  vehicleModel(i: number): number {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_vehicle_model(this.handle, i, p), 'vehicle model');
    return new Uint32Array(this.sim.buffer, p, 1)[0];
  }

  /** Turns contact between the cars' chassis boxes on or off (off for a new world). */
  setVehicleContact(on: boolean): void {
    this.sim.check(this.ex.rc_world_set_vehicle_contact(this.handle, on ? 1 : 0), 'vehicle contact');
  }

  /** Whether the cars collide with each other. */
  vehicleContact(): boolean {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_vehicle_contact(this.handle, p), 'vehicle contact');
    return new Int32Array(this.sim.buffer, p, 1)[0] !== 0;
  }

  /** Contact points car `i` shared with other cars in the last step (0 = touching none). */
  contactPoints(i: number): number {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_vehicle_contact_points(this.handle, i, p), 'contact points');
    return new Uint32Array(this.sim.buffer, p, 1)[0];
  }

  setFixedStep(dt: number): void {
    this.sim.check(this.ex.rc_world_set_fixed_step(this.handle, dt), 'fixed step');
  }

  step(dt: number, n = 1): void {
    this.sim.check(this.ex.rc_world_step(this.handle, dt, n), 'step');
  }

  /** Fixed steps for a frame of `frameTime` s; returns how many were taken. */
  advance(frameTime: number): number {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_advance(this.handle, frameTime, p), 'advance');
    return new Uint32Array(this.sim.buffer, p, 1)[0];
  }

  alpha(): number {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_interpolation_alpha(this.handle, p), 'alpha');
    return new Float64Array(this.sim.buffer, p, 1)[0];
  }

  /** All poses, interpolated by `alpha`: a view over wasm memory (valid until the next call). */
  poses(alpha: number): Float64Array {
    const need = this.vehicleCount() * POSE_DOUBLES;
    if (need > this.poseCap) {
      if (this.poseBuf) this.ex.rc_free(this.poseBuf, this.poseCap * 8);
      this.poseCap = Math.max(need, POSE_DOUBLES);
      this.poseBuf = this.ex.rc_alloc(this.poseCap * 8);
      this.poseView = null;
    }
    this.sim.check(this.ex.rc_world_write_poses(this.handle, alpha, this.poseBuf, this.poseCap), 'poses');
    // Re-create the view only when memory has grown (the old buffer is then detached).
    if (!this.poseView || this.poseView.buffer !== this.sim.buffer) {
      this.poseView = new Float64Array(this.sim.buffer, this.poseBuf, this.poseCap);
    }
    return this.poseView.subarray(0, need);
  }

  /** Rangefinder readings (m) of every car, K = `origins.length / 3` rays each, ray k
   * from `origins[3k..]` (m, body frame) along `directions[3k..]` (body frame), within
   * `range` m (`Infinity` where a ray meets nothing); seeing the other cars' boxes if
   * `vehicles` (`rc_world_rangefinders`, `_seeing_vehicles`). A copy, (N x K) row-major. */
  rangefinders(origins: Float64Array, directions: Float64Array, range: number, vehicles: boolean): Float64Array {
    const k = origins.length / 3;
    const n = this.vehicleCount();
    const bytes = [origins.length * 8, directions.length * 8, n * k * 8];
    const [op, dp, out] = bytes.map((b) => this.ex.rc_alloc(Math.max(b, 8)));
    try {
      new Float64Array(this.sim.buffer, op, origins.length).set(origins);
      new Float64Array(this.sim.buffer, dp, directions.length).set(directions);
      const read = vehicles ? this.ex.rc_world_rangefinders_seeing_vehicles : this.ex.rc_world_rangefinders;
      this.sim.check(read(this.handle, op, dp, k, range, out, n * k), 'rangefinders');
      return new Float64Array(this.sim.buffer, out, n * k).slice();
    } finally {
      [op, dp, out].forEach((ptr, i) => this.ex.rc_free(ptr, Math.max(bytes[i], 8)));
    }
  }

  /** State of vehicle i (RcVehicleState, see STATE): a view valid until the next call. */
  state(i: number): Float64Array {
    this.sim.check(this.ex.rc_vehicle_get_state(this.handle, i, this.stateBuf, STATE.size * 8), 'state');
    if (!this.stateView || this.stateView.buffer !== this.sim.buffer) {
      this.stateView = new Float64Array(this.sim.buffer, this.stateBuf, STATE.size);
    }
    return this.stateView;
  }

  /** Vehicle `i` as a vehicle snapshot (rc_vehicle_save: its model's parameters, state,
   * held controls and the world's clock), a copy the caller keeps. */
  save(i: number): Uint8Array {
    const s = this.sim, ex = this.ex, len = s.scratchPtr;
    s.check(ex.rc_vehicle_save(this.handle, i, 0, 0, len), 'save size');
    const n = new Uint32Array(s.buffer, len, 1)[0]; // usize is 32-bit in wasm32
    const buf = ex.rc_alloc(n);
    try {
      s.check(ex.rc_vehicle_save(this.handle, i, buf, n, len), 'save');
      return new Uint8Array(s.buffer, buf, n).slice();
    } finally {
      ex.rc_free(buf, n);
    }
  }

  /** Restores vehicle `i` (and the world's clock) from `bytes` of [[save]] (or of the
   * core's `Vehicle::to_bytes`): throws, changing nothing, when the bytes are cut,
   * changed or foreign, or their parameters are none of this world's models. */
  restore(i: number, bytes: Uint8Array): void {
    const s = this.sim, ex = this.ex;
    const buf = ex.rc_alloc(bytes.length);
    try {
      new Uint8Array(s.buffer, buf, bytes.length).set(bytes);
      s.check(ex.rc_vehicle_restore(this.handle, i, buf, bytes.length), 'restore');
    } finally {
      ex.rc_free(buf, bytes.length);
    }
  }

  hash(): string {
    const p = this.sim.scratchPtr;
    this.sim.check(this.ex.rc_world_state_hash(this.handle, p), 'hash');
    return new BigUint64Array(this.sim.buffer, p, 1)[0].toString(16).padStart(16, '0');
  }

  terrain(): TerrainData {
    const s = this.sim, ex = this.ex, p = s.scratchPtr, h = this.handle;
    s.check(ex.rc_world_terrain_grid(h, p, GRID_SIZE), 'grid');
    const gf = new Float64Array(s.buffer, p, 5).slice();
    const gu = new Uint32Array(s.buffer, p + 40, 4).slice();
    const [nx, ny, kind, surfaceCount] = gu;
    const n = nx * ny;
    const hp = ex.rc_alloc(n * 8), sp = ex.rc_alloc(n);
    s.check(ex.rc_world_terrain_heights(h, hp, n), 'heights');
    s.check(ex.rc_world_terrain_surfaces(h, sp, n), 'surfaces');
    const heights = new Float64Array(s.buffer, hp, n).slice();
    const surfaces = new Uint8Array(s.buffer, sp, n).slice();
    ex.rc_free(hp, n * 8);
    ex.rc_free(sp, n);
    const palette = [];
    for (let i = 0; i < surfaceCount; i++) {
      s.check(ex.rc_world_surface(h, i, p, SURFACE_SIZE), 'surface');
      palette.push({ friction: new Float64Array(s.buffer, p, 1)[0], name: s.cstr(p + 8) });
    }
    s.check(ex.rc_world_primitive_count(h, p), 'primitive count');
    const count = new Uint32Array(s.buffer, p, 1)[0];
    const primitives: TerrainData['primitives'] = [];
    for (let i = 0; i < count; i++) {
      s.check(ex.rc_world_primitive(h, i, p, PRIMITIVE_SIZE), 'primitive');
      const d = new Float64Array(s.buffer, p, 12).slice();
      primitives.push({
        kind: d[0] === 0 ? 'box' : 'ramp', position: [...d.subarray(1, 4)],
        rotation: [...d.subarray(4, 8)], size: [...d.subarray(8, 11)], friction: d[11],
      });
    }
    let mesh: TerrainData['mesh'];
    if (kind === GROUND_MESH) {
      s.check(ex.rc_world_terrain_mesh_size(h, p, p + 4), 'mesh size');
      const [nv, nt] = new Uint32Array(s.buffer, p, 2).slice();
      const vp = ex.rc_alloc(nv * 24), ip = ex.rc_alloc(nt * 12), tp = ex.rc_alloc(nt);
      try {
        s.check(ex.rc_world_terrain_mesh(h, vp, 3 * nv, ip, 3 * nt), 'mesh');
        s.check(ex.rc_world_terrain_mesh_surfaces(h, tp, nt), 'mesh surfaces');
        mesh = {
          vertices: new Float64Array(s.buffer, vp, 3 * nv).slice(), indices: new Uint32Array(s.buffer, ip, 3 * nt).slice(),
          surfaces: new Uint8Array(s.buffer, tp, nt).slice(),
        };
      } finally {
        ex.rc_free(vp, nv * 24);
        ex.rc_free(ip, nt * 12);
        ex.rc_free(tp, nt);
      }
    }
    return {
      kind, nx, ny, cellSize: gf[2], origin: [gf[0], gf[1]], minHeight: gf[3], maxHeight: gf[4],
      heights, surfaces, palette, primitives, mesh,
    };
  }
}
