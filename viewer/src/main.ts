// rollcage viewer: drive the car on 3D terrain in real time.
//
// Frames: everything simulated is drawn inside `simRoot`, whose one rotation turns the
// simulation's Z-up world into three.js's Y-up. That rotation is the only place the two
// conventions meet; meshes, poses and debug lines below are all in simulation
// coordinates (x forward/east, y left/north, z up).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import GUI from 'lil-gui';
import { GROUND_PER_WHEEL, GROUND_WHEEL_DISC, Params, PARAM, PARAM_U32, POSE_DOUBLES, Sim, STATE, WHEEL, World, TerrainData, type ScenarioFile } from './rollcage';
import { fleetLoops, spawnFleet } from './fleet';
import { Plot } from './plot';

const DT = 1 / 240;
/** RC_SPRING_STIFFNESS: the suspension is given as Ks and Kd per wheel. */
const SPRING_STIFFNESS = 1;
const FLEET = 200;
const SURFACE_COLOURS: Record<string, number> = {
  asphalt: 0x55585c, wet_asphalt: 0x3b4654, gravel: 0xa08e6e, grass: 0x4f7f3a, snow: 0xeef2f5, ice: 0xa8d8f0,
};

const hud = document.getElementById('hud')!;
const errorBox = document.getElementById('error')!;
/** How long a message stays up (ms): long enough to read a refused edit's reason. */
const ERROR_SHOWN_MS = 8000;
let errorTimer: ReturnType<typeof setTimeout> | undefined;
function showError(e: unknown): void {
  errorBox.textContent = String(e instanceof Error ? e.message : e);
  errorBox.style.display = 'block';
  // A new message gets its full time: an earlier one's timer must not hide it early.
  clearTimeout(errorTimer);
  errorTimer = setTimeout(() => (errorBox.style.display = 'none'), ERROR_SHOWN_MS);
}

// --- three.js scene -------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
document.getElementById('view')!.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x9cc3e6);
scene.fog = new THREE.Fog(0x9cc3e6, 150, 420);
const camera = new THREE.PerspectiveCamera(60, window.innerWidth / window.innerHeight, 0.1, 1000);
scene.add(new THREE.HemisphereLight(0xdfefff, 0x56503f, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(60, 120, 40);
scene.add(sun);

/** The one Z-up -> Y-up conversion: sim (x, y, z) is drawn at three (x, z, -y). */
const simRoot = new THREE.Group();
simRoot.rotation.x = -Math.PI / 2;
scene.add(simRoot);
simRoot.updateMatrixWorld();
const toView = (x: number, y: number, z: number, out = new THREE.Vector3()) =>
  out.set(x, y, z).applyMatrix4(simRoot.matrixWorld);

const orbit = new OrbitControls(camera, renderer.domElement);
orbit.enabled = false;

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

// --- terrain ----------------------------------------------------------------------
let terrainGroup = new THREE.Group();
/** A mesh ground as drawn: flat-shaded triangles in the colour of each one's surface
 * (concrete where an asphalt triangle rises off the ground), with the same faint 10 m
 * checker as the grid. */
function buildMeshTerrain(t: TerrainData, m: NonNullable<TerrainData['mesh']>): THREE.Mesh {
  const n = m.indices.length;
  const pos = new Float32Array(3 * n), col = new Float32Array(3 * n);
  const c = new THREE.Color();
  for (let k = 0; k < n; k++) {
    const v = m.indices[k];
    const [x, y, z] = [m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]];
    pos.set([x, y, z], 3 * k);
    // Colour and checker by the triangle's first corner, so each has one shade.
    const f = m.indices[k - (k % 3)];
    const name = t.palette[m.surfaces[(k / 3) | 0]]?.name ?? 'asphalt';
    c.setHex(name === 'asphalt' && m.vertices[3 * f + 2] > 0.05 ? 0xb8b6ad : SURFACE_COLOURS[name] ?? 0x777777);
    const checker = ((Math.floor(m.vertices[3 * f] / 10) + Math.floor(m.vertices[3 * f + 1] / 10)) & 1) ? 0.93 : 1.0;
    c.multiplyScalar(checker);
    col.set([c.r, c.g, c.b], 3 * k);
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
  geo.computeVertexNormals();
  return new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ vertexColors: true }));
}

/** Most grid vertices drawn: a 1025 x 1025 grid (12.6 MB of positions, as many of
 * colours and normals, 25 MB of indices), so a 2049 x 2049 one is drawn at every second
 * sample. A larger grid is drawn at every `stride`-th sample. */
const MAX_DRAWN_GRID_VERTICES = 1025 * 1025;

/** The sample indices drawn along an axis of `n` samples: every `stride`-th, and the
 * last, so the drawn grid covers the whole extent. */
function drawnSamples(n: number, stride: number): number[] {
  const out: number[] = [];
  for (let i = 0; i < n - 1; i += stride) out.push(i);
  out.push(n - 1);
  return out;
}

/** The smallest stride whose drawn grid of an `nx` x `ny` heightfield has at most
 * `MAX_DRAWN_GRID_VERTICES` vertices. */
function gridStride(nx: number, ny: number): number {
  let s = 1;
  while ((Math.ceil((nx - 1) / s) + 1) * (Math.ceil((ny - 1) / s) + 1) > MAX_DRAWN_GRID_VERTICES) s++;
  return s;
}

/** What the last grid terrain drew: its stride and vertex count (for the page's tests). */
let drawnGrid = { stride: 1, vertices: 0 };

/** A heightfield (or a plane sampled on a grid) as drawn: every sample up to
 * `MAX_DRAWN_GRID_VERTICES`, beyond that every `gridStride`-th (the physics keeps every
 * sample; a drawn cell then spans several of the world's, so a car can look a little
 * above or into a drawn slope between the samples drawn). */
function buildGridTerrain(t: TerrainData): THREE.Mesh {
  const { nx, ny, cellSize, origin, heights, surfaces, palette } = t;
  const stride = gridStride(nx, ny);
  const is = drawnSamples(nx, stride), js = drawnSamples(ny, stride);
  const mx = is.length, my = js.length;
  const pos = new Float32Array(mx * my * 3);
  const col = new Float32Array(mx * my * 3);
  const c = new THREE.Color();
  for (let v = 0; v < my; v++) {
    for (let u = 0; u < mx; u++) {
      const i = is[u], j = js[v];
      const k = j * nx + i, q = v * mx + u;
      pos.set([origin[0] + i * cellSize, origin[1] + j * cellSize, heights[k]], 3 * q);
      c.setHex(SURFACE_COLOURS[palette[surfaces[k]]?.name] ?? 0x777777);
      // A faint checker every 10 m helps to judge speed.
      const checker = ((Math.floor((origin[0] + i * cellSize) / 10) + Math.floor((origin[1] + j * cellSize) / 10)) & 1) ? 0.93 : 1.0;
      c.multiplyScalar(checker);
      col.set([c.r, c.g, c.b], 3 * q);
    }
  }
  drawnGrid = { stride, vertices: mx * my };
  // Two triangles per cell, split along the same diagonal as the heightfield:
  // (0,0),(1,0),(1,1) and (0,0),(1,1),(0,1).
  const idx = new Uint32Array((mx - 1) * (my - 1) * 6);
  let n = 0;
  for (let v = 0; v < my - 1; v++) {
    for (let u = 0; u < mx - 1; u++) {
      const a = v * mx + u, b = a + 1, d = a + mx, e = d + 1;
      idx.set([a, b, e, a, e, d], n);
      n += 6;
    }
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
  geo.setIndex(new THREE.BufferAttribute(idx, 1));
  geo.computeVertexNormals();
  return new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ vertexColors: true }));
}

function buildTerrain(t: TerrainData): THREE.Group {
  const g = new THREE.Group();
  if (t.mesh) g.add(buildMeshTerrain(t, t.mesh));
  else g.add(buildGridTerrain(t));
  for (const p of t.primitives) {
    const mat = new THREE.MeshLambertMaterial({ color: p.kind === 'ramp' ? 0xc07a3a : 0xd8d8d8 });
    let mesh: THREE.Mesh;
    if (p.kind === 'box') {
      mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * p.size[0], 2 * p.size[1], 2 * p.size[2]), mat);
    } else {
      const [l, w, h] = p.size;
      const v = [0, -w / 2, 0, l, -w / 2, 0, l, -w / 2, h, 0, w / 2, 0, l, w / 2, 0, l, w / 2, h];
      const f = [0, 1, 2, 3, 5, 4, 0, 2, 5, 0, 5, 3, 1, 4, 5, 1, 5, 2, 0, 3, 4, 0, 4, 1];
      const wg = new THREE.BufferGeometry();
      wg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v), 3));
      wg.setIndex(f);
      mesh = new THREE.Mesh(wg.toNonIndexed(), mat);
      mesh.geometry.computeVertexNormals();
    }
    mesh.position.set(p.position[0], p.position[1], p.position[2]);
    mesh.quaternion.set(p.rotation[0], p.rotation[1], p.rotation[2], p.rotation[3]);
    g.add(mesh);
  }
  return g;
}

// --- cars -------------------------------------------------------------------------
interface CarMeshes { body: THREE.Object3D; wheels: THREE.Object3D[]; group: THREE.Group }
function carGeometry(p: Params): { body: THREE.BufferGeometry; wheel: THREE.BufferGeometry } {
  const he = p.f64.subarray(PARAM.chassis_half_extents, PARAM.chassis_half_extents + 3);
  const cc = p.f64.subarray(PARAM.chassis_center, PARAM.chassis_center + 3);
  const body = new THREE.BoxGeometry(2 * he[0], 2 * he[1] * 0.8, 2 * he[2] * 0.75); // narrower than the contact box so the wheels show
  body.translate(cc[0], cc[1], cc[2] - he[2] * 0.25 + 0.05);
  const r = p.get('wheel_radius');
  const wheel = new THREE.CylinderGeometry(r, r, 0.24, 16); // axis = local y = the axle
  return { body, wheel };
}
const playerMat = new THREE.MeshLambertMaterial({ color: 0xd23a2a });
const wheelMat = new THREE.MeshLambertMaterial({ color: 0x202020 });
const fleetMat = new THREE.MeshLambertMaterial({ color: 0x3a6fd2 });
const spokeMat = new THREE.MeshLambertMaterial({ color: 0xbbbbbb });
/** Materials that live as long as the page: never disposed with the meshes using them. */
const sharedMats = new Set<THREE.Material>([playerMat, wheelMat, fleetMat, spokeMat]);

/** Frees what the GPU holds for everything under `o` (geometries, instance buffers, and
 * materials other than the shared ones): three.js keeps an object's buffers until it is
 * disposed, so a mesh only removed from the scene leaks them. */
function disposeTree(o: THREE.Object3D): void {
  o.traverse((c) => {
    const mesh = c as THREE.Mesh;
    mesh.geometry?.dispose();
    const mats = Array.isArray(mesh.material) ? mesh.material : mesh.material ? [mesh.material] : [];
    for (const m of mats) if (!sharedMats.has(m)) m.dispose();
    if ((c as THREE.InstancedMesh).isInstancedMesh) (c as THREE.InstancedMesh).dispose();
  });
}
let player: CarMeshes | null = null;
/** The other cars, one pair of instanced meshes per model they are on. */
let fleets: { bodies: THREE.InstancedMesh; wheels: THREE.InstancedMesh }[] = [];
/** Per car c >= 1: its fleet and instance. */
let fleetSlot: { f: number; k: number }[] = [];
/** Per car: the model it is on (0, the panel's, unless a scenario file says otherwise). */
let carModel: number[] = [];
/** Per model: its parameters as last applied (its cars are drawn from them). */
let modelParams: Params[] = [];
/** Per model: the parameters the panel's edits of it start from (a preset or a file's). */
let modelBases: Params[] = [];
/** Per model: the panel's slider values for it, while another model is edited. */
let modelPanels: (typeof settings)[] = [];
/** Per model: its label in the panel (the first car on it). */
let modelLabels: string[] = ['0'];
/** The model the panel's sliders show (and edits apply to). */
let shownModel = 0;

function buildCars(p: Params, count: number): void {
  for (const o of [player?.group, ...fleets.flatMap((f) => [f.bodies, f.wheels])]) {
    if (o) { simRoot.remove(o); disposeTree(o); }
  }
  const { body, wheel } = carGeometry(p);
  const spoke = new THREE.BoxGeometry(1.9 * p.get('wheel_radius'), 0.26, 0.06);
  const group = new THREE.Group();
  const b = new THREE.Mesh(body, playerMat);
  group.add(b);
  // Spokes: a thin box through each wheel so spin is visible.
  const wheels = [0, 1, 2, 3].map(() => {
    const w = new THREE.Group();
    w.add(new THREE.Mesh(wheel, wheelMat));
    w.add(new THREE.Mesh(spoke, spokeMat));
    group.add(w);
    return w;
  });
  player = { body: b, wheels, group };
  simRoot.add(group);
  fleets = [];
  fleetSlot = [];
  const byModel = new Map<number, number[]>();
  for (let c = 1; c < count; c++) {
    const m = carModel[c] ?? 0;
    if (!byModel.has(m)) byModel.set(m, []);
    byModel.get(m)!.push(c);
  }
  for (const [m, cars] of byModel) {
    const g = m === 0 ? { body, wheel } : carGeometry(modelParams[m]);
    const bodies = new THREE.InstancedMesh(g.body, fleetMat, cars.length);
    const wheels = new THREE.InstancedMesh(g.wheel, wheelMat, 4 * cars.length);
    bodies.frustumCulled = wheels.frustumCulled = false;
    simRoot.add(bodies, wheels);
    cars.forEach((c, k) => { fleetSlot[c] = { f: fleets.length, k }; });
    fleets.push({ bodies, wheels });
  }
}

const tmpM = new THREE.Matrix4(), tmpQ = new THREE.Quaternion(), tmpP = new THREE.Vector3(), one = new THREE.Vector3(1, 1, 1);
function applyPoses(poses: Float64Array, count: number): void {
  const set = (o: THREE.Object3D, k: number) => {
    o.position.set(poses[k], poses[k + 1], poses[k + 2]);
    o.quaternion.set(poses[k + 3], poses[k + 4], poses[k + 5], poses[k + 6]);
  };
  if (player) {
    set(player.body, 0);
    player.wheels.forEach((w, i) => set(w, 7 * (i + 1)));
  }
  for (let c = 1; c < count; c++) {
    const slot = fleetSlot[c];
    if (!slot) continue;
    const f = fleets[slot.f];
    const k = c * POSE_DOUBLES;
    for (let s = 0; s < 5; s++) {
      const o = k + 7 * s;
      tmpP.set(poses[o], poses[o + 1], poses[o + 2]);
      tmpQ.set(poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6]);
      tmpM.compose(tmpP, tmpQ, one);
      if (s === 0) f.bodies.setMatrixAt(slot.k, tmpM);
      else f.wheels.setMatrixAt(4 * slot.k + s - 1, tmpM);
    }
  }
  for (const f of fleets) {
    f.bodies.instanceMatrix.needsUpdate = true;
    f.wheels.instanceMatrix.needsUpdate = true;
  }
}

// --- debug drawing: contact normals (green) and tyre forces (yellow) ----------------
const debugGeo = new THREE.BufferGeometry();
debugGeo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(16 * 3), 3));
debugGeo.setAttribute('color', new THREE.BufferAttribute(new Float32Array(16 * 3), 3));
const debugLines = new THREE.LineSegments(debugGeo, new THREE.LineBasicMaterial({ vertexColors: true, depthTest: false }));
debugLines.renderOrder = 10;
debugLines.frustumCulled = false;
simRoot.add(debugLines);
function drawDebug(s: Float64Array, forceScale: number): void {
  const pos = debugGeo.getAttribute('position') as THREE.BufferAttribute;
  const col = debugGeo.getAttribute('color') as THREE.BufferAttribute;
  for (let i = 0; i < 4; i++) {
    const w = STATE.wheels + i * WHEEL.size;
    const on = s[w + WHEEL.in_contact] > 0;
    const p = [s[w + WHEEL.contact_point], s[w + WHEEL.contact_point + 1], s[w + WHEEL.contact_point + 2]];
    const n = on ? [s[w + WHEEL.contact_normal], s[w + WHEEL.contact_normal + 1], s[w + WHEEL.contact_normal + 2]] : [0, 0, 0];
    const f = on ? [s[w + WHEEL.tyre_force], s[w + WHEEL.tyre_force + 1], s[w + WHEEL.tyre_force + 2]] : [0, 0, 0];
    const nl = on ? s[w + WHEEL.load] * forceScale : 0;
    pos.setXYZ(4 * i, p[0], p[1], p[2]);
    pos.setXYZ(4 * i + 1, p[0] + n[0] * nl, p[1] + n[1] * nl, p[2] + n[2] * nl);
    pos.setXYZ(4 * i + 2, p[0], p[1], p[2]);
    pos.setXYZ(4 * i + 3, p[0] + f[0] * forceScale, p[1] + f[1] * forceScale, p[2] + f[2] * forceScale);
    col.setXYZ(4 * i, 0.2, 1, 0.3); col.setXYZ(4 * i + 1, 0.2, 1, 0.3);
    col.setXYZ(4 * i + 2, 1, 0.9, 0.1); col.setXYZ(4 * i + 3, 1, 0.9, 0.1);
  }
  pos.needsUpdate = col.needsUpdate = true;
}

// --- rangefinders: a fan of rays from the driven car, seeing the ground and other cars --
/** The fan: 9 rays from the car's centre of mass, 6 degrees down, -40 to +40 degrees of
 * yaw (body frame), read within FAN_RANGE m. */
const FAN_RAYS = 9, FAN_RANGE = 40;
const fanOrigins = new Float64Array(3 * FAN_RAYS);
const fanDirections = new Float64Array(3 * FAN_RAYS);
for (let k = 0; k < FAN_RAYS; k++) {
  const yaw = ((-40 + 10 * k) * Math.PI) / 180, dip = (6 * Math.PI) / 180;
  fanDirections.set([Math.cos(yaw) * Math.cos(dip), Math.sin(yaw) * Math.cos(dip), -Math.sin(dip)], 3 * k);
}
const fanGeo = new THREE.BufferGeometry();
fanGeo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(2 * FAN_RAYS * 3), 3));
fanGeo.setAttribute('color', new THREE.BufferAttribute(new Float32Array(2 * FAN_RAYS * 3), 3));
const fanLines = new THREE.LineSegments(fanGeo, new THREE.LineBasicMaterial({ vertexColors: true, depthTest: false }));
fanLines.renderOrder = 10;
fanLines.frustumCulled = false;
fanLines.visible = false;
simRoot.add(fanLines);
/** The driven car's last readings (m; Infinity where a ray met nothing). */
let fanReadings: number[] = [];
/** `v` turned by the unit quaternion `q` = [x, y, z, w]. */
function rotate(q: ArrayLike<number>, v: number[]): number[] {
  const [x, y, z, w] = [q[0], q[1], q[2], q[3]];
  const t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])];
  return [v[0] + w * t[0] + (y * t[2] - z * t[1]), v[1] + w * t[1] + (z * t[0] - x * t[2]), v[2] + w * t[2] + (x * t[1] - y * t[0])];
}
/** Reads the fan on every car (the other cars seen), draws car 0's: each ray to what it
 * met, red when near and green far, or its whole range in grey where it met nothing. */
function drawFan(s: Float64Array): void {
  const all = world.rangefinders(fanOrigins, fanDirections, FAN_RANGE, true);
  fanReadings = Array.from(all.subarray(0, FAN_RAYS));
  const pos = fanGeo.getAttribute('position') as THREE.BufferAttribute;
  const col = fanGeo.getAttribute('color') as THREE.BufferAttribute;
  const q = s.subarray(STATE.rotation, STATE.rotation + 4);
  const p = [s[STATE.position], s[STATE.position + 1], s[STATE.position + 2]];
  for (let k = 0; k < FAN_RAYS; k++) {
    const u = rotate(q, Array.from(fanDirections.subarray(3 * k, 3 * k + 3)));
    const d = fanReadings[k];
    const len = Number.isFinite(d) ? d : FAN_RANGE;
    pos.setXYZ(2 * k, p[0], p[1], p[2]);
    pos.setXYZ(2 * k + 1, p[0] + u[0] * len, p[1] + u[1] * len, p[2] + u[2] * len);
    const near = Number.isFinite(d) ? 1 - d / FAN_RANGE : -1;
    const [r, g, b] = near < 0 ? [0.5, 0.5, 0.5] : [near, 1 - near, 0.1];
    col.setXYZ(2 * k, r, g, b); col.setXYZ(2 * k + 1, r, g, b);
  }
  pos.needsUpdate = col.needsUpdate = true;
}

// --- input ----------------------------------------------------------------------------
const keys = new Set<string>();
/** The keys that drive (and reset, and switch the camera). */
const DRIVING_KEYS = new Set(['KeyW', 'KeyA', 'KeyS', 'KeyD', 'KeyR', 'KeyC', 'Space', 'ArrowUp', 'ArrowDown', 'ArrowLeft', 'ArrowRight']);
/** Whether keys on `t` are typing (a number or text box), not driving. */
function typingInto(t: EventTarget | null): boolean {
  if (t instanceof HTMLTextAreaElement || (t instanceof HTMLElement && t.isContentEditable)) return true;
  return t instanceof HTMLInputElement && !['checkbox', 'radio', 'button', 'submit', 'reset', 'range', 'color'].includes(t.type);
}
// Window level in the capture phase, so a driving key reaches the car before a focused
// picker, button or checkbox of the panel acts on it (a <select> keeps focus after a
// pick, and there S, D or an arrow would pick another scene or preset); in a number box
// the keys are typing and left alone.
window.addEventListener('keydown', (e) => {
  if (typingInto(e.target)) return;
  if (DRIVING_KEYS.has(e.code)) e.preventDefault();
  keys.add(e.code);
  if (e.code === 'KeyR') resetCar();
  if (e.code === 'KeyC') setCamera(cameraMode === 'chase' ? 'orbit' : 'chase');
}, { capture: true });
window.addEventListener('keyup', (e) => {
  keys.delete(e.code);
  if (!typingInto(e.target) && DRIVING_KEYS.has(e.code)) e.preventDefault(); // Space on a focused button
}, { capture: true });
window.addEventListener('blur', () => keys.clear());
let reverseGear = false;
let steer = 0;
let padResetHeld = false;

function readControls(frameDt: number, forwardSpeed: number) {
  let up = keys.has('KeyW') || keys.has('ArrowUp') ? 1 : 0;
  let down = keys.has('KeyS') || keys.has('ArrowDown') ? 1 : 0;
  let steerTarget = (keys.has('KeyA') || keys.has('ArrowLeft') ? 1 : 0) - (keys.has('KeyD') || keys.has('ArrowRight') ? 1 : 0);
  let handbrake = keys.has('Space') ? 1 : 0;
  const pad = navigator.getGamepads?.().find((g) => g && g.connected);
  if (pad) {
    const ax = pad.axes[0] ?? 0;
    if (Math.abs(ax) > 0.12) steerTarget = -ax;
    up = Math.max(up, pad.buttons[7]?.value ?? 0);
    down = Math.max(down, pad.buttons[6]?.value ?? 0);
    handbrake = Math.max(handbrake, pad.buttons[0]?.value ?? 0);
    const resetNow = !!pad.buttons[3]?.pressed;
    if (resetNow && !padResetHeld) resetCar();
    padResetHeld = resetNow;
  }
  // Steering eases towards the target (about 0.25 s lock to lock on a keyboard).
  const rate = 4 * frameDt;
  steer += Math.max(-rate, Math.min(rate, steerTarget - steer));
  let throttle = 0, brake = 0;
  // W drives forward (braking first while rolling back); S brakes, then reverses once stopped.
  if (up > 0) {
    if (reverseGear && forwardSpeed < -0.5) brake = up; else { reverseGear = false; throttle = up; }
  }
  if (down > 0) {
    if (!reverseGear && forwardSpeed > 0.5) brake = down; else { reverseGear = true; throttle = down; }
  }
  return { throttle, brake, steer, handbrake, reverse: reverseGear };
}

// --- cameras ----------------------------------------------------------------------------
let cameraMode: 'chase' | 'orbit' = 'chase';
const carView = new THREE.Vector3(), lastCarView = new THREE.Vector3();
function setCamera(mode: 'chase' | 'orbit'): void {
  cameraMode = mode;
  orbit.enabled = mode === 'orbit';
  if (mode === 'orbit') orbit.target.copy(carView);
  settings.camera = mode;
  gui.controllersRecursive().forEach((c) => c.updateDisplay());
}
const chaseFrom = new THREE.Vector3();
function updateCamera(s: Float64Array, frameDt: number): void {
  toView(s[STATE.position], s[STATE.position + 1], s[STATE.position + 2], carView);
  if (cameraMode === 'chase') {
    const yaw = s[STATE.yaw];
    const p = s.subarray(STATE.position, STATE.position + 3);
    toView(p[0] - 8 * Math.cos(yaw), p[1] - 8 * Math.sin(yaw), p[2] + 3, chaseFrom);
    const k = 1 - Math.exp(-6 * frameDt);
    camera.position.lerp(chaseFrom, k);
    camera.lookAt(carView.x, carView.y + 0.8, carView.z);
  } else {
    // Orbit follows the car: move camera and target by the car's displacement.
    const d = carView.clone().sub(lastCarView);
    camera.position.add(d);
    orbit.target.add(d);
    orbit.update();
  }
  lastCarView.copy(carView);
}

// --- simulation state and panels -----------------------------------------------------------
let sim: Sim;
let world: World;
let terrain: TerrainData;
let scenarioFile: ScenarioFile | null = null; // from ?scenario=FILE.json (`rollcage view`)
let base: Params; // the preset as loaded
let staticLoad = 3700;
const plot = new Plot(document.getElementById('plot') as HTMLCanvasElement, 10);
const settings = {
  scene: 'demo', preset: 'sedan', cars: 1, collide: false, model: 0,
  suspension_frequency_hz: 1.4, suspension_damping_ratio: 0.35,
  suspension_stiffness: 29000, suspension_damping: 2300, cornering_constant: 0.4,
  tyre_grip: 1, drive_force: 6600, drag_constant: 0.38, mass: 1500, com_height_shift: 0,
  anti_roll_stiffness_front: 0, anti_roll_stiffness_rear: 0,
  paper_literal: false, wheel_disc: false, debug: true, rangefinders: false, camera: 'chase' as 'chase' | 'orbit',
  reset: () => resetCar(),
};
const gui = new GUI({ title: 'rollcage' });
/** The parameters the panel's number boxes edit, by their `Params` field names. */
const PANEL_FIELDS = ['suspension_frequency_hz', 'suspension_damping_ratio', 'suspension_stiffness', 'suspension_damping',
  'anti_roll_stiffness_front', 'anti_roll_stiffness_rear',
  'cornering_constant', 'tyre_grip', 'drive_force', 'drag_constant', 'mass'] as const;
/** The suspension's pair the core reads for `p`'s spring mode: frequency and damping
 * ratio, or (RC_SPRING_STIFFNESS) Ks and Kd per wheel. The other pair is ignored by the
 * core, so the panel neither shows nor writes it. */
const stiffnessSprings = (p: Params) => p.u32[PARAM_U32.spring_mode] === SPRING_STIFFNESS;
const unusedSpringFields = (p: Params): readonly string[] => stiffnessSprings(p)
  ? ['suspension_frequency_hz', 'suspension_damping_ratio'] : ['suspension_stiffness', 'suspension_damping'];
/** What the panel holds per model: its boxes and checkbox. */
const PANEL_STATE = [...PANEL_FIELDS, 'com_height_shift', 'paper_literal', 'wheel_disc'] as const;
const springControllers: Record<string, ReturnType<GUI['add']>> = {};
let driveController: ReturnType<GUI['add']> | null = null;
/** Upper end of the E box (N) where 5 m g, the most the core takes, is above it. */
const DRIVE_FORCE_MAX = 30000;
/** Shows the suspension boxes of the base's spring mode, hides the other pair, and
 * narrows two ranges to what the core takes: f from the lowest frequency whose static
 * sag g / (2 pi f)^2 fits in the rest length, E up to 5 m g at the panel's mass. */
function fitPanel(): void {
  const unused = unusedSpringFields(base);
  for (const [f, c] of Object.entries(springControllers)) c.show(!unused.includes(f));
  const g = Math.hypot(base.f64[PARAM.gravity], base.f64[PARAM.gravity + 1], base.f64[PARAM.gravity + 2]);
  const fMin = Math.sqrt(g / base.get('suspension_rest_length')) / (2 * Math.PI);
  // In 1/20 Hz, the box's step (n / 20 is the double nearest the 2-decimal value it shows).
  springControllers.suspension_frequency_hz?.min(Math.min(Math.ceil(fMin * 20 + 1e-9) / 20, settings.suspension_frequency_hz));
  // The core's bound is 5 m max(|g|, standard g) (VehicleParams::validate).
  driveController?.max(Math.min(DRIVE_FORCE_MAX, Math.floor((5 * settings.mass * Math.max(g, 9.80665)) / 100) * 100));
}

function paramsFromPanel(): Params {
  const p = base.clone();
  const unused = unusedSpringFields(base);
  for (const f of PANEL_FIELDS) if (!unused.includes(f)) p.set(f, settings[f]);
  // Inertia scales with mass (same shape of body).
  const k = settings.mass / base.get('mass');
  for (let i = 0; i < 9; i++) p.f64[PARAM.inertia + i] = base.f64[PARAM.inertia + i] * k;
  // CoM height: raising the CoM by dz moves every body-frame point down by dz.
  const dz = settings.com_height_shift;
  for (let i = 0; i < 4; i++) p.f64[PARAM.wheel_mounts + 3 * i + 2] -= dz;
  p.f64[PARAM.chassis_center + 2] -= dz;
  // The readings: the base's own while the checkbox says what they are (a scenario car's
  // may be the paper's, or a mix), the paper's or the project's once it is toggled.
  const q = settings.paper_literal === sim.hasPaperReadings(base) ? p : sim.withReadings(p, settings.paper_literal);
  // R1 with the wheel's shape, or once unticked the project's cast in its place.
  if (settings.wheel_disc) q.u32[PARAM_U32.ground_plane] = GROUND_WHEEL_DISC;
  else if (q.u32[PARAM_U32.ground_plane] === GROUND_WHEEL_DISC) q.u32[PARAM_U32.ground_plane] = GROUND_PER_WHEEL;
  return q;
}

/** Whether `p` has its wheels as discs (R1 `RC_GROUND_WHEEL_DISC`). */
const hasWheelDiscs = (p: Params) => p.u32[PARAM_U32.ground_plane] === GROUND_WHEEL_DISC;

/** Applies the panel to the model it edits: rebuilds that model, keeps every state. */
function applyParams(): void {
  try {
    applyPanel();
    applied = { panel: { ...settings }, base };
  } catch (e) {
    // Refused by the core's validation: the model runs on unchanged, so the panel goes
    // back to what it runs (else the refused value stays in its box and every later
    // edit, built from the whole panel, is refused with it).
    if (applied) {
      base = applied.base;
      for (const f of PANEL_STATE) (settings as Record<string, unknown>)[f] = applied.panel[f];
      fitPanel();
      gui.controllersRecursive().forEach((c) => c.updateDisplay());
    }
    showError(`${e instanceof Error ? e.message : e} (edit refused; the panel shows what the model runs)`);
  }
}

/** The panel's values and base parameters the shown model was last built from (null
 * before its first build in this world). */
let applied: { panel: typeof settings; base: Params } | null = null;

/** Builds the shown model from the panel (throws, changing nothing, if the core refuses). */
function applyPanel(): void {
  const p = paramsFromPanel();
  const m = shownModel;
  if (m === 0) {
    world.setParams(p);
    staticLoad = (p.get('mass') * 9.80665) / 4;
  } else {
    world.setModelParams(m, p);
  }
  modelParams[m] = p;
  modelBases[m] = base;
  buildCars(modelParams[0], world.vehicleCount());
  fitPanel();
}

/** Points the panel at model `m`: its sliders show that model's values, and edits and
 * presets apply to it. */
function selectModel(m: number): void {
  // Save the panel under the model it showed until now: lil-gui has already written the
  // new choice into `settings.model` when it calls the picker's onChange.
  modelPanels[shownModel] = { ...settings };
  shownModel = m;
  settings.model = m;
  base = modelBases[m];
  const saved = modelPanels[m];
  for (const f of PANEL_STATE) {
    (settings as Record<string, unknown>)[f] = saved ? saved[f] : f === 'com_height_shift' ? 0 : f === 'paper_literal' ? sim.hasPaperReadings(base) : f === 'wheel_disc' ? hasWheelDiscs(base) : base.get(f);
  }
  applied = { panel: { ...settings }, base }; // what model m runs
  fitPanel();
  gui.controllersRecursive().forEach((c) => c.updateDisplay());
}

/** The panel's model picker, rebuilt when the world's models change. */
let modelPicker: ReturnType<GUI['add']> | null = null;
function refreshModelPicker(): void {
  const options = Object.fromEntries(modelLabels.map((l, m) => [l, m]));
  modelPicker = modelPicker!.options(options).name('edits model').onChange((m: number) => selectModel(m));
  modelPicker.updateDisplay();
}

function loadPreset(name: string): void {
  useParams(sim.preset(name));
}

/** Makes `p` the panel's base parameters and applies them. A file's parameters (`own`)
 * also set the readings checkbox to theirs; a preset takes the checkbox as it is. */
function useParams(p: Params, own = false): void {
  base = p;
  if (own) {
    settings.paper_literal = sim.hasPaperReadings(p);
    settings.wheel_disc = hasWheelDiscs(p);
  }
  for (const f of PANEL_FIELDS) settings[f] = base.get(f);
  settings.com_height_shift = 0;
  fitPanel();
  gui.controllersRecursive().forEach((c) => c.updateDisplay());
  applyParams();
}

function loadScene(name: string): void {
  world?.destroy();
  const sc = scenarioFile && name === scenarioLabel() ? scenarioFile : null;
  world = sc ? sim.createScenarioWorld(sc) : sim.createWorld(name);
  world.setFixedStep(DT);
  lastHit = null;
  // A scenario file says whether its cars collide; the checkbox follows it.
  if (sc) settings.collide = sc.vehicle_contact ?? false;
  gui.controllersRecursive().forEach((c) => c.updateDisplay());
  world.setVehicleContact(settings.collide);
  simRoot.remove(terrainGroup);
  disposeTree(terrainGroup);
  terrain = world.terrain();
  terrainGroup = buildTerrain(terrain);
  simRoot.add(terrainGroup);
  carModel = [];
  modelParams = [];
  modelBases = [];
  modelPanels = [];
  modelLabels = ['0: all cars'];
  settings.model = shownModel = 0;
  applied = null;
  if (sc) {
    // The file's cars where it starts them, at rest (the viewer has no initial speed),
    // each on a model of its own parameters (cars with equal ones share it). The first
    // car's is the default model, the one the panel edits first (its picker chooses).
    world.setVehicleCount(sc.vehicles.length);
    const v0 = sc.vehicles[0];
    const key = (v: typeof v0) => `${v.params_f64.join(',')}|${v.params_u32.join(',')}`;
    const models = new Map([[key(v0), 0]]);
    sc.vehicles.forEach((v, i) => {
      let m = models.get(key(v));
      if (m === undefined) {
        const p = sim.paramsFromWords(v.params_f64, v.params_u32);
        m = world.addModel(p);
        modelParams[m] = p;
        modelBases[m] = p;
        modelLabels[m] = `${m}: ${v.name}`;
        models.set(key(v), m);
      }
      if (m !== 0) world.setVehicleModel(i, m);
      carModel[i] = m;
      world.place(i, v.start[0], v.start[1], v.start[2], v.start[3]);
    });
    modelLabels[0] = `0: ${v0.name}`;
    refreshModelPicker();
    useParams(sim.paramsFromWords(v0.params_f64, v0.params_u32), true);
  } else {
    refreshModelPicker();
    world.setVehicleCount(1);
    world.place(0, 0, 0, 0, 0);
    setCars(settings.cars);
    applyParams();
  }
  plot.clear();
}

/** The scene picker's entry for a loaded scenario file. */
function scenarioLabel(): string {
  return scenarioFile ? `scenario: ${scenarioFile.name}` : '';
}

/** The ground's extent [x0, y0, x1, y1] (m): its drawing grid's, which for a mesh spans
 * the mesh. */
function terrainExtent(t: TerrainData): number[] {
  return [t.origin[0], t.origin[1], t.origin[0] + (t.nx - 1) * t.cellSize, t.origin[1] + (t.ny - 1) * t.cellSize];
}

function setCars(n: number): void {
  if (n > 1) spawnFleet(world, n, fleetLoops(terrainExtent(terrain))); else world.setVehicleCount(1);
  buildCars(modelParams[0] ?? paramsFromPanel(), world.vehicleCount());
}

/** How far above the car's centre of mass a reset looks for ground (m): enough for a car
 * lying on its roof or sunk a little into the ground, well under a deck it drives below. */
const RESET_SEARCH_ABOVE = 1.0;
function resetCar(): void {
  const s = world.state(0);
  // On the first ground below the car, not the topmost: under a mesh deck, the road.
  world.placeBelow(0, s[STATE.position], s[STATE.position + 1], s[STATE.position + 2] + RESET_SEARCH_ABOVE, s[STATE.yaw], 0.5);
  reverseGear = false;
}

function buildGui(): void {
  const scenes = scenarioFile ? [scenarioLabel(), ...sim.sceneNames()] : sim.sceneNames();
  gui.add(settings, 'scene', scenes).onChange((v: string) => loadScene(v));
  gui.add(settings, 'preset', sim.presetNames()).onChange((v: string) => loadPreset(v));
  gui.add(settings, 'cars', { '1 car': 1, [`${FLEET} cars`]: FLEET }).name('cars').onChange((v: number) => setCars(v));
  gui.add(settings, 'collide').name('cars collide').onChange((v: boolean) => world.setVehicleContact(v));
  const m = gui.addFolder('model (applied live)');
  modelPicker = m.add(settings, 'model', { '0: all cars': 0 }).name('edits model');
  springControllers.suspension_frequency_hz = m.add(settings, 'suspension_frequency_hz', 0.5, 4, 0.05).name('suspension f (Hz)').onChange(applyParams);
  springControllers.suspension_damping_ratio = m.add(settings, 'suspension_damping_ratio', 0, 1.5, 0.01).name('damping ratio').onChange(applyParams);
  springControllers.suspension_stiffness = m.add(settings, 'suspension_stiffness', 2000, 200000, 100).name('spring Ks (N/m)').onChange(applyParams);
  springControllers.suspension_damping = m.add(settings, 'suspension_damping', 0, 20000, 10).name('damper Kd (N s/m)').onChange(applyParams);
  m.add(settings, 'anti_roll_stiffness_front', 0, 100000, 500).name('anti-roll bar front (N/m)').onChange(applyParams);
  m.add(settings, 'anti_roll_stiffness_rear', 0, 100000, 500).name('anti-roll bar rear (N/m)').onChange(applyParams);
  m.add(settings, 'cornering_constant', 0.05, 3, 0.01).name('Ka cornering (1/m)').onChange(applyParams);
  m.add(settings, 'tyre_grip', 0.1, 2, 0.01).name('tyre grip (x Kf)').onChange(applyParams);
  driveController = m.add(settings, 'drive_force', 0, DRIVE_FORCE_MAX, 100).name('E drive force (N)').onChange(applyParams);
  m.add(settings, 'drag_constant', 0, 3, 0.01).name('Kr drag (kg/m)').onChange(applyParams);
  m.add(settings, 'mass', 200, 5000, 10).name('mass (kg)').onChange(applyParams);
  m.add(settings, 'com_height_shift', -0.3, 0.6, 0.01).name('CoM height shift (m)').onChange(applyParams);
  m.add(settings, 'paper_literal').name('paper-literal readings').onChange(applyParams);
  m.add(settings, 'wheel_disc').name('wheel discs (kerbs)').onChange(applyParams);
  const v = gui.addFolder('view');
  v.add(settings, 'debug').name('contact normals / forces');
  v.add(settings, 'rangefinders').name('rangefinder fan (40 m)');
  v.add(settings, 'camera', ['chase', 'orbit']).onChange((c: 'chase' | 'orbit') => setCamera(c));
  v.add(settings, 'reset').name('reset car (R)');
}

// --- hits ------------------------------------------------------------------------------------
/** The driven car's hardest hit of its latest crash: closing speed (m/s), the impulse's
 * size (N s), the other car and when (simulated s). */
let lastHit: { speed: number; impulse: number; other: number; time: number } | null = null;

/** Takes the driven car's (car 0's) pairs of the frame's steps from the contact report.
 * A pair that closed faster than 0.5 m/s is a hit; the HUD shows the latest. */
function noteHits(time: number): void {
  for (const p of world.contactPairs()) {
    if (p.a !== 0 && p.b !== 0) continue;
    if (p.approachSpeed < 0.5) continue;
    const impulse = Math.hypot(...p.impulse);
    if (lastHit && time - lastHit.time < 0.5 && lastHit.speed >= p.approachSpeed) continue;
    lastHit = { speed: p.approachSpeed, impulse, other: p.a === 0 ? p.b : p.a, time };
  }
}

// --- frame loop ----------------------------------------------------------------------------
const frameWork: number[] = []; // ms of JS work per frame (sim + scene update + draw calls)
let last = performance.now();
let hudTimer = 0, plotTimer = 0, frames = 0;
let stepsLastFrame = 0;
let throttleSince = -1; // simulated time at which the throttle was last pressed (-1: released)

function frame(now: number): void {
  const t0 = performance.now();
  const frameDt = Math.min(0.25, Math.max(0, (now - last) / 1000));
  last = now;
  const s0 = world.state(0);
  const c = readControls(frameDt, s0[STATE.forward_speed]);
  world.setControls(0, c);
  if (c.throttle > 0 && throttleSince < 0) throttleSince = s0[STATE.time];
  if (c.throttle === 0) throttleSince = -1;
  stepsLastFrame = world.advance(frameDt);
  const n = world.vehicleCount();
  applyPoses(world.poses(world.alpha()), n);
  const s = world.state(0);
  if (settings.collide && stepsLastFrame > 0) noteHits(s[STATE.time]);
  debugLines.visible = settings.debug;
  if (settings.debug) drawDebug(s, 1 / staticLoad);
  fanLines.visible = settings.rangefinders;
  if (settings.rangefinders) drawFan(s);
  updateCamera(s, frameDt);
  plotTimer += frameDt;
  if (plotTimer >= 1 / 30) {
    plotTimer = 0;
    plot.push(s[STATE.time], s[STATE.speed] * 3.6, (s[STATE.roll] * 180) / Math.PI,
      [0, 1, 2, 3].map((i) => s[STATE.wheels + i * WHEEL.size + WHEEL.load] / staticLoad));
  }
  hudTimer += frameDt;
  if (hudTimer >= 0.1) { hudTimer = 0; updateHud(s, c); plot.draw(); }
  renderer.render(scene, camera);
  frameWork.push(performance.now() - t0);
  if (frameWork.length > 600) frameWork.shift();
  frames++;
  requestAnimationFrame(frame);
}

function updateHud(s: Float64Array, c: { throttle: number; brake: number; steer: number; reverse: boolean }): void {
  const deg = (r: number) => ((r * 180) / Math.PI).toFixed(1).padStart(6);
  const names = ['FL', 'FR', 'RL', 'RR'];
  const wheels = names.map((nm, i) => {
    const w = STATE.wheels + i * WHEEL.size;
    return `${nm} ${s[w + WHEEL.in_contact] ? 'on ' : 'off'} ${(s[w + WHEEL.load] / 1000).toFixed(2).padStart(5)} kN`;
  });
  const sorted = [...frameWork].sort((a, b) => a - b);
  hud.textContent =
    `speed    ${(s[STATE.forward_speed] * 3.6).toFixed(1).padStart(6)} km/h ${c.reverse ? '(R)' : ''}\n` +
    `roll     ${deg(s[STATE.roll])} deg   pitch ${deg(s[STATE.pitch])} deg\n` +
    `airborne ${s[STATE.airborne_time].toFixed(2).padStart(6)} s   chassis contacts ${s[STATE.chassis_contacts]}\n` +
    `${wheels[0]}   ${wheels[1]}\n${wheels[2]}   ${wheels[3]}\n` +
    `throttle ${c.throttle.toFixed(2)} brake ${c.brake.toFixed(2)} steer ${c.steer.toFixed(2)}\n` +
    `cars ${world.vehicleCount()}  steps/frame ${stepsLastFrame}  frame work ${(sorted[sorted.length >> 1] ?? 0).toFixed(2)} ms` +
    (lastHit ? `\nlast hit ${lastHit.speed.toFixed(1)} m/s, ${(lastHit.impulse / 1000).toFixed(2)} kN s (car ${lastHit.other}) ${(s[STATE.time] - lastHit.time).toFixed(1)} s ago` : '') +
    (settings.paper_literal ? '\nmodel: paper-literal readings' : '') +
    (settings.wheel_disc ? '\nwheels: discs' : '') +
    (settings.rangefinders ? `\nahead ${Number.isFinite(fanReadings[4]) ? `${fanReadings[4].toFixed(1)} m` : 'clear'} (rangefinder fan)` : '');
}

// --- start ------------------------------------------------------------------------------------
async function start(): Promise<void> {
  const params = new URLSearchParams(location.search);
  const bytes = await (await fetch('rollcage.wasm')).arrayBuffer();
  sim = await Sim.load(bytes);
  settings.scene = params.get('scene') ?? 'demo';
  settings.cars = Number(params.get('cars') ?? 1) > 1 ? FLEET : 1;
  const scenarioUrl = params.get('scenario');
  if (scenarioUrl) {
    const res = await fetch(scenarioUrl);
    if (!res.ok) throw new Error(`scenario ${scenarioUrl}: HTTP ${res.status} (write it with \`rollcage view FILE\`)`);
    scenarioFile = (await res.json()) as ScenarioFile;
    settings.scene = scenarioLabel();
    settings.cars = 1;
  }
  base = sim.preset(settings.preset);
  buildGui();
  loadScene(settings.scene);
  if (!scenarioFile) loadPreset(settings.preset);
  camera.position.set(-10, 5, 0);
  // A hook for tests and the console: read the simulation without touching the page.
  (window as any).rollcage = {
    sim, get world() { return world; },
    fan: () => fanReadings,
    state: () => {
      const s = world.state(0);
      return { x: s[STATE.position], y: s[STATE.position + 1], z: s[STATE.position + 2], yaw: s[STATE.yaw],
        speed: s[STATE.speed], forwardSpeed: s[STATE.forward_speed], time: s[STATE.time],
        wheelsOnGround: [0, 1, 2, 3].filter((i) => s[STATE.wheels + i * WHEEL.size + WHEEL.in_contact] > 0).length,
        throttleSince,
        params: { mass: base.get('mass'), drive_force: base.get('drive_force') } };
    },
    car: (i: number) => {
      const s = world.state(i);
      const load = [0, 1, 2, 3].reduce((a, w) => a + s[STATE.wheels + w * WHEEL.size + WHEEL.load], 0);
      return { x: s[STATE.position], y: s[STATE.position + 1], z: s[STATE.position + 2],
        forwardSpeed: s[STATE.forward_speed], pitch: s[STATE.pitch], time: s[STATE.time],
        load, model: world.vehicleModel(i),
        /** Kf under each wheel, FL, FR, RL, RR. */
        friction: [0, 1, 2, 3].map((w) => s[STATE.wheels + w * WHEEL.size + WHEEL.surface_friction]) };
    },
    vehicleCount: () => world.vehicleCount(),
    terrainTriangles: () => (terrain.mesh ? terrain.mesh.indices.length / 3 : 0),
    /** The heightfield's drawn grid: every `stride`-th sample, `vertices` of them. */
    terrainGrid: () => ({ ...drawnGrid, nx: terrain.nx, ny: terrain.ny }),
    scene: () => settings.scene,
    rollingResistance: () => base.get('rolling_resistance'),
    setCars: (n: number) => { settings.cars = n; setCars(n); },
    /** The labels of the panel's model picker (tests edit through the picker itself). */
    modelChoices: () => [...modelLabels],
    frameWork: () => [...frameWork],
    frames: () => frames,
    /** Distance (m) from the camera to the car it looks at, and the camera mode. */
    camera: () => ({ distance: camera.position.distanceTo(carView), mode: cameraMode }),
    stepsLastFrame: () => stepsLastFrame,
    /** The driven car's latest hit (`noteHits`), or null. */
    lastHit: () => lastHit,
  };
  requestAnimationFrame((t) => { last = t; frame(t); });
}
start().catch((e) => { console.error(e); hud.textContent = `failed to start: ${e}`; });
