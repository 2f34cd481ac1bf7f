// The viewer in real Chromium (Debian's /usr/bin/chromium, driven by playwright-core):
// loads with no console errors, the car settles, W drives it forward a plausible
// distance, A turns it left, a screenshot is saved and is not blank, and 200 cars run
// (median frame time reported), a scenario file from `rollcage view` loads and behaves
// on its slope, a mixed fleet from one has each car on its own model, and on the mesh
// overpass a car drives up onto the deck. The panel's checks drive the real controls
// (its pickers, number boxes and the keyboard): edits free the GPU buffers they replace
// (4b), a refused edit is put back (4c), keys drive while a picker has focus (4d), a
// mixed fleet's models are edited one at a time (7b), 200 cars fit a scenario's ground
// (7c), R under a deck stays under it (8b), and a scenario car keeps its paper readings
// (11) and is tuned by Ks and Kd on stiffness springs (12), and wheel discs come from a
// file and go with the panel's box (15), and the rangefinder fan reads the ground (16).
// Run by
// `make browser-test` after `make viewer`.
import { chromium, type Page } from 'playwright-core';
import { mkdtempSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
// @ts-ignore: plain JS module next to the page
import { serve } from '../serve.mjs';

const here = dirname(fileURLToPath(import.meta.url)); // viewer/dist-test
const root = join(here, '../dist');
const results = join(here, '../test-results');
mkdirSync(results, { recursive: true });

let passed = 0, failed = 0;
function check(name: string, ok: boolean, detail: string): void {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}: ${detail}`);
  if (ok) passed++; else failed++;
}

interface SimState { x: number; y: number; z: number; yaw: number; speed: number; forwardSpeed: number; time: number; throttleSince: number; wheelsOnGround: number; params: { mass: number; drive_force: number } }
const state = (page: Page) => page.evaluate(() => (window as any).rollcage.state() as SimState);
const waitSimTime = async (page: Page, t: number) =>
  page.waitForFunction((t) => (window as any).rollcage?.state().time >= t, t, { timeout: 30_000 });

// The tuning panel as a user drives it: a lil-gui row is found by its label; a picker is
// set by choosing an option of its <select>, a number by typing into its box and
// pressing Enter (lil-gui's own input and change handlers run, as for a person).
const control = (page: Page, name: string) =>
  page.locator('.lil-gui .lil-controller').filter({ has: page.locator('.lil-name').getByText(name, { exact: true }) }).first();
const pick = (page: Page, name: string, label: string) => control(page, name).locator('select').selectOption({ label });
async function typeInto(page: Page, name: string, value: number): Promise<void> {
  const input = control(page, name).locator('input');
  await input.fill(String(value));
  await input.press('Enter');
}
/** What a row shows: a picker's chosen label, a number box's text, a checkbox's state. */
const shown = (page: Page, name: string) => control(page, name).evaluate((c) => {
  const sel = c.querySelector('select');
  if (sel) return sel.options[sel.selectedIndex]?.textContent ?? '';
  const i = c.querySelector('input')!;
  return i.type === 'checkbox' ? String(i.checked) : i.value;
});
/** Runs one check's steps; an exception fails that check only, so the later ones still run. */
async function checking(name: string, body: () => Promise<void>): Promise<void> {
  try { await body(); } catch (e) { check(name, false, String(e).split('\n')[0]); }
}

const server: any = await serve(root, 0);
const url = `http://127.0.0.1:${server.address().port}/`;
const profile = mkdtempSync(join(tmpdir(), 'rollcage-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  viewport: { width: 640, height: 360 },
  args: [
    '--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    // WebGL without a GPU: ANGLE on SwiftShader, the software Vulkan renderer.
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  ],
});
// Animation-frame timestamps with an offset a check can add to: a jump of 30 s is what
// the page sees on its first frame after its tab was hidden (or the machine slept) for
// 30 s, since the browser runs no frames in between.
await context.addInitScript(() => {
  const w = window as any, raf = window.requestAnimationFrame.bind(window);
  w.__rafOffset = 0;
  window.requestAnimationFrame = (cb: FrameRequestCallback) => raf((t) => cb(t + w.__rafOffset));
});
// Live WebGL buffers: createBuffer less deleteBuffer, counted in every page, so a check
// can see the page free what it no longer draws.
await context.addInitScript(() => {
  const w = window as any;
  w.__liveBuffers = 0;
  for (const P of [WebGL2RenderingContext.prototype, WebGLRenderingContext.prototype] as any[]) {
    const create = P.createBuffer, del = P.deleteBuffer;
    P.createBuffer = function (this: any) { const b = create.call(this); if (b) w.__liveBuffers++; return b; };
    P.deleteBuffer = function (this: any, b: any) { if (b) w.__liveBuffers--; return del.call(this, b); };
  }
});
const liveBuffers = (page: Page) => page.evaluate(() => (window as any).__liveBuffers as number);
/** Waits for `n` more animation frames of the page (each draws the scene once). */
const frames = (page: Page, n: number) => page.evaluate(async (n) => {
  const r = (window as any).rollcage, f0 = r.frames();
  while (r.frames() < f0 + n) await new Promise((ok) => requestAnimationFrame(ok));
}, n);
const t0 = Date.now();
try {
  const page = context.pages()[0] ?? (await context.newPage());
  const errors: string[] = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });

  // 1. Settles: after 2 s of simulated time on flat asphalt, at rest on four wheels.
  await waitSimTime(page, 2.0);
  const rest = await state(page);
  check('car settles on the terrain', rest.wheelsOnGround === 4 && rest.speed < 0.05 && rest.z > 0.3 && rest.z < 0.9,
    `4 wheels expected on the ground, got ${rest.wheelsOnGround}; speed ${rest.speed.toFixed(4)} m/s; CoM at z = ${rest.z.toFixed(3)} m`);

  // 1b. Back from a hidden tab: the first frame after 30 s without frames is clamped to
  // 0.25 s (60 steps of 1/240 s, under rc_world_advance's cap of 64), not 30 s of
  // catching up (7200 steps) nor a spiral, and the car parked before is still parked.
  const back = await page.evaluate(async () => {
    const r = (window as any).rollcage, f0 = r.frames(), t0 = r.state().time;
    (window as any).__rafOffset += 30_000;
    while (r.frames() < f0 + 1) await new Promise((ok) => requestAnimationFrame(ok));
    const first = { dt: r.state().time - t0, steps: r.stepsLastFrame() };
    const t1 = r.state().time;
    while (r.frames() < f0 + 2) await new Promise((ok) => requestAnimationFrame(ok));
    return { first, nextDt: r.state().time - t1, s: r.state() };
  });
  check('a frame after 30 s hidden is one clamped frame', Math.abs(back.first.dt - 0.25) < 1e-9 && back.first.steps === 60
    && back.nextDt <= 0.25 + 1e-9 && back.s.speed < 0.05 && back.s.wheelsOnGround === 4,
    `first frame back: ${back.first.steps} steps, ${back.first.dt.toFixed(4)} s simulated (0.25 s, 60 steps expected); next ${back.nextDt.toFixed(4)} s; still at rest: ${back.s.speed.toFixed(4)} m/s on ${back.s.wheelsOnGround} wheels`);

  // 2. W for 2 s. From rest on flat asphalt the propulsion gives a = mu * E / m
  // (eq. (7) with mu = 0.9 for asphalt times tyre grip 1), so d = a T^2 / 2 over the
  // simulated time T the throttle was applied. Upper bound 1.03x: nothing else pushes
  // the car forward on flat ground (3% for the suspension's pitch settling the CoM).
  // Lower bound 0.85x: rolling resistance (1.2% of g, 3% of a), air drag (< 1% at
  // 8 m/s) and the few steps the force takes to build as the front wheels unload.
  const s0 = await state(page);
  await page.keyboard.down('KeyW');
  await page.waitForTimeout(2000);
  const s1 = await state(page);
  await page.keyboard.up('KeyW');
  // T runs from the step the throttle was first applied (the page records it), so a
  // slow software-rendered frame between key press and its first step does not count.
  const T = s1.time - s1.throttleSince;
  const a = (0.9 * s0.params.drive_force) / s0.params.mass;
  const expected = 0.5 * a * T * T;
  const dx = s1.x - s0.x, dy = s1.y - s0.y;
  check('holding W drives forward a plausible distance', dx > 0.85 * expected && dx < 1.03 * expected && Math.abs(dy) < 0.05 * dx,
    `moved ${dx.toFixed(2)} m along +x (sideways ${dy.toFixed(3)} m) in T = ${T.toFixed(3)} s of simulated time; a = mu E / m = ${a.toFixed(2)} m/s^2 gives ${expected.toFixed(2)} m, accepted [${(0.85 * expected).toFixed(2)}, ${(1.03 * expected).toFixed(2)}]`);

  // 2b. The chase camera followed: it sits 8 m behind and 3 m above the car's centre of
  // mass (8.5 m away) and eases there with a 1/6 s time constant, so after 2 s of
  // driving it is within 8.5 m plus the lag (under 3 m at the 8 m/s reached).
  const cam = await page.evaluate(() => (window as any).rollcage.camera());
  check('the chase camera follows the car', cam.mode === 'chase' && cam.distance > 6 && cam.distance < 11.5,
    `camera ${cam.distance.toFixed(2)} m from the car after it drove ${dx.toFixed(1)} m (6-11.5 m accepted)`);

  // 3. A turns left: yaw (positive counter-clockwise seen from above) increases.
  const y0 = (await state(page)).yaw;
  await page.keyboard.down('KeyW');
  await page.keyboard.down('KeyA');
  await page.waitForTimeout(1200);
  const y1 = (await state(page)).yaw;
  await page.keyboard.up('KeyA');
  await page.keyboard.up('KeyW');
  check('steering with A turns left', y1 - y0 > 0.1, `yaw ${y0.toFixed(3)} -> ${y1.toFixed(3)} rad`);

  // 4. Screenshot, and the canvas is not blank (luminance spread of its pixels).
  await page.screenshot({ path: join(results, 'screenshot.png') });
  const spread = await page.evaluate(() => {
    const gl = document.querySelector('#view canvas') as HTMLCanvasElement;
    const c = document.createElement('canvas');
    c.width = 320; c.height = 180;
    const ctx = c.getContext('2d')!;
    ctx.drawImage(gl, 0, 0, c.width, c.height);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sum2 = 0;
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      sum += l; sum2 += l * l;
    }
    const mean = sum / n;
    return Math.sqrt(Math.max(0, sum2 / n - mean * mean));
  });
  check('screenshot is not blank', spread > 8, `luminance standard deviation ${spread.toFixed(1)} (of 255), saved test-results/screenshot.png`);

  // 4b. No GPU buffers leak: 6 edits of the mass box (each rebuilds the cars' meshes; a
  // leak kept about 24 buffers an edit) and two scene switches through the scene picker
  // (each rebuilds the terrain), a few frames drawn after each, end with as many live
  // WebGL buffers as before, give or take 4.
  await checking('slider edits and scene switches free the GPU buffers they replace', async () => {
    await frames(page, 3);
    const before = await liveBuffers(page);
    for (let i = 1; i <= 6; i++) { await typeInto(page, 'mass (kg)', 1500 + 10 * i); await frames(page, 2); }
    const afterEdits = await liveBuffers(page);
    for (const sc of ['flat', 'demo']) { await pick(page, 'scene', sc); await frames(page, 3); }
    await typeInto(page, 'mass (kg)', 1500);
    await frames(page, 3);
    const after = await liveBuffers(page);
    check('slider edits and scene switches free the GPU buffers they replace', Math.abs(afterEdits - before) <= 4 && Math.abs(after - before) <= 4,
      `live WebGL buffers ${before} before, ${afterEdits} after 6 mass edits, ${after} after 2 scene switches (within 4 of the start expected)`);
  });

  // 4c. A refused edit leaves the model as it runs and the panel with it: with E at
  // 30000 N, a mass of 500 kg (5 m g = 24517 N, the most E the core takes) is refused
  // with the reason in red, the mass box goes back to 1500 kg, and a valid edit after it
  // (tyre grip 1.5) goes through. The f box starts at the lowest frequency whose static
  // sag fits the suspension, so typing 0.6 Hz gives that one, which the model takes.
  await checking('a refused edit puts its box back and later edits go through', async () => {
    const err = () => page.evaluate(() => { const e = document.getElementById('error')!; return e.style.display === 'block' ? e.textContent ?? '' : ''; });
    const model = () => page.evaluate(() => { const p = (window as any).rollcage.world.params(); return { mass: p.get('mass'), grip: p.get('tyre_grip'), e: p.get('drive_force'), f: p.get('suspension_frequency_hz') }; });
    await typeInto(page, 'E drive force (N)', 30000);
    await typeInto(page, 'mass (kg)', 500);
    const refused = await err(), massShown = Number(await shown(page, 'mass (kg)'));
    await typeInto(page, 'tyre grip (x Kf)', 1.5);
    const p = await model();
    await typeInto(page, 'suspension f (Hz)', 0.6);
    const fShown = Number(await shown(page, 'suspension f (Hz)')), q = await model();
    await pick(page, 'preset', 'suv');
    await pick(page, 'preset', 'sedan');
    check('a refused edit puts its box back and later edits go through',
      refused.includes('drive_force') && massShown === 1500 && p.mass === 1500 && p.grip === 1.5 && p.e === 30000 && fShown > 0.6 && Math.abs(q.f - fShown) < 1e-9,
      `mass 500 kg with E 30000 N: "${refused}"; the mass box then shows ${massShown} kg, the model runs ${p.mass} kg; ` +
      `tyre grip 1.5 then runs ${p.grip} (E ${p.e} N); typing f 0.6 Hz gives ${fShown} Hz in the box and ${q.f} Hz in the model`);
  });

  // 4d. Driving keys go to the car while a picker has focus: after choosing "flat" in the
  // scene picker (a <select> keeps focus), S, D and the arrows leave the scene as it is,
  // and W held 1 s drives the car forward.
  await checking('driving keys drive while the scene picker has focus', async () => {
    const sel = control(page, 'scene').locator('select');
    await sel.selectOption({ label: 'flat' });
    await sel.focus();
    await waitSimTime(page, 0.5);
    for (const k of ['KeyS', 'KeyD', 'ArrowDown', 'ArrowUp', 'ArrowRight']) { await page.keyboard.down(k); await page.waitForTimeout(150); await page.keyboard.up(k); }
    await page.waitForTimeout(300);
    const scene1 = await page.evaluate(() => (window as any).rollcage.scene()), picked = await shown(page, 'scene');
    const a = await state(page);
    await page.keyboard.down('KeyW');
    await waitSimTime(page, a.time + 1.0);
    await page.keyboard.up('KeyW');
    const b = await state(page);
    const focused = await page.evaluate(() => document.activeElement?.tagName ?? '');
    await sel.selectOption({ label: 'demo' });
    await sel.blur();
    check('driving keys drive while the scene picker has focus', scene1 === 'flat' && picked === 'flat' && b.x - a.x > 0.3 && focused === 'SELECT',
      `with the ${focused} focused, after S, D and arrows the scene is "${scene1}", the picker shows "${picked}" (flat expected); W held 1 s moved the car ${(b.x - a.x).toFixed(2)} m (over 0.3 expected)`);
  });

  // 5. 200 cars: they drive, stay finite, and the frame time is measured.
  await page.evaluate(() => (window as any).rollcage.setCars(200));
  await waitSimTime(page, (await state(page)).time + 3);
  const timing = await page.evaluate(() => new Promise<{ intervals: number[]; work: number[] }>((resolve) => {
    const intervals: number[] = [];
    let prev = performance.now();
    const start = (window as any).rollcage.frameWork().length;
    const tick = (t: number) => {
      intervals.push(t - prev); prev = t;
      if (intervals.length < 40) requestAnimationFrame(tick);
      else resolve({ intervals: intervals.slice(1), work: (window as any).rollcage.frameWork().slice(-100) });
    };
    void start;
    requestAnimationFrame(tick);
  }));
  const median = (v: number[]) => { const s = [...v].sort((a, b) => a - b); return s[s.length >> 1]; };
  const fleet = await page.evaluate(() => {
    const w = (window as any).rollcage.world;
    const n = w.vehicleCount();
    const p: Float64Array = w.poses(1);
    let finite = true, moving = 0;
    for (let i = 0; i < p.length; i++) if (!Number.isFinite(p[i])) finite = false;
    for (let c = 1; c < n; c++) if (w.state(c)[16] > 3) moving++;
    return { n, finite, moving };
  });
  check('200-car mode runs', fleet.n === 200 && fleet.finite && fleet.moving > 150,
    `${fleet.n} cars, all poses finite: ${fleet.finite}, ${fleet.moving} of ${fleet.n - 1} autopilot cars above 3 m/s`);
  // The simulation's share of a 60 Hz frame (4 steps of 1/240 s for all 200 cars),
  // timed inside the page, so it is wasm in Chromium's V8 independent of rendering.
  const simMs = await page.evaluate(() => {
    const w = (window as any).rollcage.world;
    const t: number[] = [];
    for (let r = 0; r < 30; r++) { const a = performance.now(); w.step(1 / 240, 4); t.push(performance.now() - a); }
    t.sort((a, b) => a - b);
    return t[t.length >> 1];
  });
  console.log(`simulation of one 60 Hz frame (4 steps x 200 cars) in Chromium: median ${simMs.toFixed(2)} ms = ${(simMs * 1e6 / 800).toFixed(0)} ns per vehicle-step`);
  console.log(`frame time with 200 cars in headless Chromium (SwiftShader WebGL): median JS frame work ${median(timing.work).toFixed(2)} ms (sim + scene update + draw submission), median frame interval ${median(timing.intervals).toFixed(2)} ms over ${timing.intervals.length} frames`);

  // 6. A scenario file (written by `rollcage view scenarios/parking_slope.toml` before
  // this test): two sedans on a 15 degree plane, one facing uphill, one across. The
  // viewer applies no brake, so the uphill car rolls back with a = g (sin t - c_rr cos t)
  // (gravity along the slope less rolling resistance; air drag below 3 m/s is under
  // 0.5 % of it, hence the 3 % tolerance, with the suspension's pitch settling), while
  // the car across the slope is held by eq. (9) and must not move.
  await page.goto(`${url}?scenario=test-scenario.json`);
  await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
  const sc = await page.evaluate(() => ({ n: (window as any).rollcage.vehicleCount(), scene: (window as any).rollcage.scene(), crr: (window as any).rollcage.rollingResistance() }));
  check('a scenario file loads with its cars', sc.n === 2 && sc.scene === 'scenario: parking_slope', `${sc.n} cars (2 expected), scene "${sc.scene}"`);
  const car = (i: number) => page.evaluate((i) => (window as any).rollcage.car(i), i) as Promise<{ x: number; y: number; z: number; forwardSpeed: number; pitch: number; time: number }>;
  await waitSimTime(page, 0.5);
  const [a0, b0] = [await car(0), await car(1)];
  await waitSimTime(page, a0.time + 1.0);
  const [a1, b1] = [await car(0), await car(1)];
  const th = (15 * Math.PI) / 180;
  const want = -9.80665 * (Math.sin(th) - sc.crr * Math.cos(th));
  const acc = (a1.forwardSpeed - a0.forwardSpeed) / (a1.time - a0.time);
  check('the uphill car rolls back at g (sin - c_rr cos) of the slope', Math.abs(acc - want) < 0.03 * Math.abs(want),
    `a = ${acc.toFixed(3)} m/s^2 over ${(a1.time - a0.time).toFixed(2)} s, expected ${want.toFixed(3)} (+-3 %)`);
  await page.screenshot({ path: join(results, 'scenario.png') });
  const moved = Math.hypot(b1.x - b0.x, b1.y - b0.y);
  check('the car across the slope stays put', moved < 0.01, `moved ${(moved * 1000).toFixed(2)} mm in ${(b1.time - b0.time).toFixed(2)} s`);

  // 7. A mixed fleet (viewer/test/mixed_fleet.toml: sedan, SUV, sedan, buggy parked on
  // flat ground): each car is on a model of its own parameters, the two sedans on one,
  // and at rest its four wheel loads carry its own weight m g (1 % for what is left of
  // the settling after 3 s).
  const mixed = JSON.parse(readFileSync(join(root, 'test-mixed.json'), 'utf8')) as { vehicles: { name: string; params_f64: number[]; params_u32: number[] }[] };
  await page.goto(`${url}?scenario=test-mixed.json`);
  await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
  await waitSimTime(page, 3.0);
  const cars = await Promise.all(mixed.vehicles.map((_, i) => page.evaluate((i) => (window as any).rollcage.car(i), i))) as { load: number; model: number }[];
  await page.screenshot({ path: join(results, 'mixed.png') });
  const models = cars.map((c) => c.model).join(',');
  check('a mixed fleet puts each car on a model of its own parameters', models === '0,1,0,2', `models ${models} (0,1,0,2 expected)`);
  const loads = mixed.vehicles.map((v, i) => cars[i].load / (v.params_f64[0] * 9.80665));
  check('each car of the mixed fleet rests on wheels that carry its own weight', loads.every((r) => Math.abs(r - 1) < 0.01),
    mixed.vehicles.map((v, i) => `${v.name} ${v.params_f64[0]} kg: ${loads[i].toFixed(4)} m g`).join(', '));

  // 7b. The panel edits one model of the mixed fleet at a time, through its "edits model"
  // picker (each model named by its first car). Picking the SUV shows the SUV's values
  // (2000 kg, E 7845 N), and an edit then changes only the SUV's model: a heavier SUV
  // (2500 kg, typed into the mass box) settles on wheels that carry the new m g while the
  // sedans and the buggy keep theirs (1 % for the settle after 3 s), and the SUV's model
  // keeps the rest of the file's SUV (its E and four-wheel drive, not the sedan's). Back on
  // the sedan the mass box shows the sedan's 1500 kg.
  await checking('the panel retunes one model of a mixed fleet and only its cars', async () => {
    const choices = await page.evaluate(() => (window as any).rollcage.modelChoices()) as string[];
    const suv = mixed.vehicles[1];
    await pick(page, 'edits model', '1: suv');
    const [shownMass, shownE] = [Number(await shown(page, 'mass (kg)')), Number(await shown(page, 'E drive force (N)'))];
    const t7 = (await car(0)).time;
    await typeInto(page, 'mass (kg)', 2500);
    await waitSimTime(page, t7 + 3.0);
    const after = await Promise.all(mixed.vehicles.map((_, i) => page.evaluate((i) => (window as any).rollcage.car(i), i))) as { load: number }[];
    const masses = mixed.vehicles.map((v, i) => (i === 1 ? 2500 : v.params_f64[0]));
    const ratios = after.map((c, i) => c.load / (masses[i] * 9.80665));
    const m1 = await page.evaluate(() => { const p = (window as any).rollcage.world.modelParams(1); return { mass: p.get('mass'), e: p.get('drive_force'), drive: p.u32[1] }; });
    const m0 = await page.evaluate(() => { const p = (window as any).rollcage.world.modelParams(0); return { mass: p.get('mass'), e: p.get('drive_force') }; });
    await pick(page, 'edits model', '0: sedan');
    const backMass = Number(await shown(page, 'mass (kg)'));
    check('the panel retunes one model of a mixed fleet and only its cars',
      choices.length === 3 && shownMass === 2000 && Math.abs(shownE - suv.params_f64[32]) < 1 && ratios.every((r) => Math.abs(r - 1) < 0.01) &&
        m1.mass === 2500 && m1.e === suv.params_f64[32] && m1.drive === suv.params_u32[1] && m0.mass === 1500 && m0.e === mixed.vehicles[0].params_f64[32] && backMass === 1500,
      `models ${choices.join(' / ')}; picking the SUV shows ${shownMass} kg, E ${shownE} N (2000, ${suv.params_f64[32].toFixed(0)} expected); ` +
      `loads / (m g): ${ratios.map((r) => r.toFixed(4)).join(', ')} (SUV now 2500 kg); SUV model ${m1.mass} kg, E ${m1.e.toFixed(1)} N, drive ${m1.drive}; ` +
      `sedan model ${m0.mass} kg, E ${m0.e.toFixed(1)} N; back on the sedan the box shows ${backMass} kg`);
  });

  // 7c. "200 cars" in the scenario world (150 m square, x -60..90, y -75..75): the fleet's
  // loops are fitted inside its ground, so after 2 s every car is still over it and above
  // it (the demo's loops reach +-110 m and dropped most of the fleet off this map).
  await checking('200 cars in a scenario world stay on its ground', async () => {
    await pick(page, 'cars', '200 cars');
    await waitSimTime(page, (await car(0)).time + 2.0);
    const r = await page.evaluate(() => {
      const rc = (window as any).rollcage, t = rc.world.terrain();
      const [x0, y0] = t.origin, x1 = x0 + (t.nx - 1) * t.cellSize, y1 = y0 + (t.ny - 1) * t.cellSize;
      const n = rc.vehicleCount();
      let off = 0, below = 0, lowest = Infinity;
      for (let i = 0; i < n; i++) {
        const c = rc.car(i);
        if (!(c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1)) off++;
        if (!(c.z > t.minHeight)) below++;
        lowest = Math.min(lowest, c.z);
      }
      return { n, off, below, lowest, extent: [x0, y0, x1, y1] };
    });
    await pick(page, 'cars', '1 car');
    check('200 cars in a scenario world stay on its ground', r.n === 200 && r.off === 0 && r.below === 0,
      `${r.n} cars; ${r.off} off the ground's extent [${r.extent.join(', ')}] m, ${r.below} below its lowest point (lowest CoM z ${r.lowest.toFixed(2)} m)`);
  });

  // 8. The overpass scene, a triangle-mesh ground: it is drawn from its triangles, and a
  // car driven from the start up the ramp rides on the deck, 4.5 m above the ground,
  // at its ride height there (the 0.3-0.9 m of check 1 plus the deck's 4.5 m).
  await page.goto(`${url}?scene=overpass`);
  await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
  const tris = await page.evaluate(() => (window as any).rollcage.terrainTriangles());
  await waitSimTime(page, 1.0);
  await page.keyboard.down('KeyW');
  await page.waitForFunction(() => (window as any).rollcage.state().x > 48, null, { timeout: 30_000 });
  const deck = await state(page);
  await page.keyboard.up('KeyW');
  await page.screenshot({ path: join(results, 'overpass.png') });
  check('on the mesh overpass a car drives up onto the deck', tris === 1376 && deck.z > 4.5 + 0.3 && deck.z < 4.5 + 0.9 && Math.abs(deck.y) < 4,
    `${tris} triangles drawn (1376 expected); at x = ${deck.x.toFixed(1)} m the car is at z = ${deck.z.toFixed(3)} m, y = ${deck.y.toFixed(2)} m (deck top 4.5 m, y in [-4, 4])`);

  // 8b. R under the deck puts the car back on the road under it, not up on the deck: the
  // car is set down under the deck (x 50, facing +y, rc_vehicle_place_below from 3 m),
  // then R (the real key) is pressed; after 1 s it rests at ride height on the ground.
  await checking('R under the deck keeps the car on the road below', async () => {
    await page.evaluate(() => { const r = (window as any).rollcage; const st = r.sim.ex.rc_vehicle_place_below(r.world.handle, 0, 50, 0, 3.0, Math.PI / 2, 0); if (st) throw new Error(`place_below: status ${st}`); });
    await waitSimTime(page, (await state(page)).time + 0.5);
    const under = await state(page);
    await page.keyboard.press('KeyR');
    await waitSimTime(page, (await state(page)).time + 1.0);
    const after = await state(page);
    check('R under the deck keeps the car on the road below', under.z < 1 && after.z > 0.3 && after.z < 0.9 && Math.abs(after.x - 50) < 1 && after.wheelsOnGround === 4,
      `under the deck at z = ${under.z.toFixed(3)} m; after R at (${after.x.toFixed(2)}, ${after.y.toFixed(2)}, ${after.z.toFixed(3)}) on ${after.wheelsOnGround} wheels (ride height 0.3-0.9 m on the road expected, deck top 4.5 m)`);
  });

  // 9. A scenario on a mesh from an OBJ file (`rollcage view scenarios/bridge.toml`): the
  // world is built from the file's triangles (rc_world_create_mesh), all 224 drawn, and
  // both cars rest on the ground where the file starts them (the ride height of check 1).
  await page.goto(`${url}?scenario=test-bridge.json`);
  await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
  await waitSimTime(page, 2.0);
  const bridgeTris = await page.evaluate(() => (window as any).rollcage.terrainTriangles());
  const [c0, c1] = [await car(0), await car(1)];
  check('a mesh scenario file loads with its triangles and cars', bridgeTris === 224 && Math.abs(c0.x + 40) < 0.01 && Math.abs(c1.y + 70) < 0.01 && [c0, c1].every((c) => c.z > 0.3 && c.z < 0.9),
    `${bridgeTris} triangles (224 expected); cars at (${c0.x.toFixed(2)}, ${c0.y.toFixed(2)}, ${c0.z.toFixed(3)}) and (${c1.x.toFixed(2)}, ${c1.y.toFixed(2)}, ${c1.z.toFixed(3)})`);

  // 10. Friction patches on a mesh ground (`rollcage view viewer/test/mesh_ice.toml`):
  // the world gets the scenario's friction map through rc_world_set_surface_map, so the
  // car parked on the ice patch stands on Kf 0.1 and the one beside it on asphalt, 0.9
  // (Surface::ICE and Surface::ASPHALT), on a mesh of two triangles.
  await page.goto(`${url}?scenario=test-mesh-ice.json`);
  await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
  await waitSimTime(page, 1.0);
  const iceTris = await page.evaluate(() => (window as any).rollcage.terrainTriangles());
  const [onIce, beside] = await Promise.all([0, 1].map((i) => page.evaluate((i) => (window as any).rollcage.car(i), i))) as { friction: number[] }[];
  check('a friction patch on a mesh ground reaches the wheels on it', iceTris === 2 && onIce.friction.every((f) => f === 0.1) && beside.friction.every((f) => f === 0.9),
    `${iceTris} triangles (2 expected); Kf under the wheels on the patch ${onIce.friction.join(', ')} (0.1 expected), beside it ${beside.friction.join(', ')} (0.9 expected)`);

  // 11. A scenario car on the paper-literal readings (`readings = "paper"`,
  // viewer/test/paper_readings.toml) drives on them: the panel's checkbox starts ticked
  // from the file, the world's model has the file's ground plane, damping velocity,
  // friction limit and cornering speed floor, and an edit of another box keeps them.
  await checking('a scenario car on the paper readings drives on them', async () => {
    const file = JSON.parse(readFileSync(join(root, 'test-paper.json'), 'utf8')) as { vehicles: { params_f64: number[]; params_u32: number[] }[] };
    const want = file.vehicles[0];
    await page.goto(`${url}?scenario=test-paper.json`);
    await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
    const readings = () => page.evaluate(() => { const p = (window as any).rollcage.world.params(); return { u32: [...p.u32], floor: p.get('cornering_speed_floor'), grip: p.get('tyre_grip') }; });
    const box = await shown(page, 'paper-literal readings');
    const r0 = await readings();
    await typeInto(page, 'tyre grip (x Kf)', 1.1);
    const r1 = await readings();
    const same = (r: typeof r0) => [2, 3, 4].every((k) => r.u32[k] === want.params_u32[k]) && r.floor === want.params_f64[51];
    check('a scenario car on the paper readings drives on them', box === 'true' && same(r0) && same(r1) && r1.grip === 1.1,
      `checkbox ${box} (true expected); readings (ground plane, damping velocity, friction limit; speed floor) ${r0.u32.slice(2, 5)}; ${r0.floor} at load, ` +
      `${r1.u32.slice(2, 5)}; ${r1.floor} after tyre grip ${r1.grip} (file: ${want.params_u32.slice(2, 5)}; ${want.params_f64[51]})`);
  });

  // 12. A scenario car on stiffness springs (spring_mode = stiffness,
  // viewer/test/stiff_springs.toml: Ks 40000 N/m, Kd 3000 N s/m) gets the Ks and Kd boxes
  // in place of frequency and damping ratio (which its model ignores), showing the file's
  // values, and typing a Ks changes the spring the world's model runs.
  await checking('a stiffness-spring car is tuned by its Ks and Kd', async () => {
    await page.goto(`${url}?scenario=test-stiff.json`);
    await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
    const vis = await Promise.all(['spring Ks (N/m)', 'damper Kd (N s/m)', 'suspension f (Hz)', 'damping ratio'].map((n) => control(page, n).isVisible()));
    const ks0 = Number(await shown(page, 'spring Ks (N/m)')), kd0 = Number(await shown(page, 'damper Kd (N s/m)'));
    await typeInto(page, 'spring Ks (N/m)', 50000);
    const p = await page.evaluate(() => { const p = (window as any).rollcage.world.params(); return { ks: p.get('suspension_stiffness'), kd: p.get('suspension_damping'), mode: p.u32[0] }; });
    check('a stiffness-spring car is tuned by its Ks and Kd', vis.join() === 'true,true,false,false' && ks0 === 40000 && kd0 === 3000 && p.ks === 50000 && p.kd === 3000 && p.mode === 1,
      `Ks, Kd, f, ratio boxes visible: ${vis.join(', ')} (true, true, false, false expected); boxes show Ks ${ks0}, Kd ${kd0}; after typing Ks 50000 the model runs Ks ${p.ks}, Kd ${p.kd}, spring mode ${p.mode}`);
  });

  // 13. A heightfield larger than the page draws in full (viewer/test/big_grid.toml,
  // 1100 x 1100 samples): drawn at every second sample, 551 x 551 vertices (the last
  // row and column kept), while the world steps on all 1.21 M, and the parked car
  // rests on its four wheels.
  await checking('a large heightfield is drawn at every second sample', async () => {
    await page.goto(`${url}?scenario=test-big.json`);
    await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 60_000 });
    await waitSimTime(page, 2.0);
    const g = await page.evaluate(() => (window as any).rollcage.terrainGrid()) as { stride: number; vertices: number; nx: number; ny: number };
    const rest = await state(page);
    await page.screenshot({ path: join(results, 'big-grid.png') });
    check('a large heightfield is drawn at every second sample', g.nx === 1100 && g.ny === 1100 && g.stride === 2 && g.vertices === 551 * 551 && rest.wheelsOnGround === 4 && rest.speed < 0.05,
      `grid ${g.nx} x ${g.ny} drawn at stride ${g.stride}, ${g.vertices} vertices (stride 2, ${551 * 551} expected); car on ${rest.wheelsOnGround} wheels at ${rest.speed.toFixed(4)} m/s`);
  });

  // 14. A crash read from the world's contact report (viewer/test/crash.toml, cars
  // colliding): the driven sedan at full throttle into the one parked 3.1 m ahead of its
  // nose. The HUD's hit is the report's closing speed: v = sqrt(2 a d) with a = 3.85
  // m/s^2 (propulsion 0.45 m g less rolling resistance) over d = 3.1 m, 4.9 m/s (the C
  // example measures 4.88); 4-5.5 m/s for the drive force's ramp-up and the spring's
  // give. Its impulse on the parked car in that frame is most of the inelastic
  // exchange m v / 2 (the joint stops take out the approach within a step or two):
  // over 0.4 m v.
  await checking('a crash shows on the HUD with the contact report\'s closing speed', async () => {
    await page.goto(`${url}?scenario=test-crash.json`);
    await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
    await waitSimTime(page, 1.0);
    await page.keyboard.down('KeyW');
    await page.waitForFunction(() => (window as any).rollcage.lastHit() !== null, null, { timeout: 30_000 });
    await page.keyboard.up('KeyW');
    const hit = await page.evaluate(() => (window as any).rollcage.lastHit()) as { speed: number; impulse: number; other: number };
    const hud = await page.locator('#hud').textContent() ?? '';
    const least = 0.4 * 1500 * hit.speed;
    check('a crash shows on the HUD with the contact report\'s closing speed', hit.other === 1 && hit.speed > 4 && hit.speed < 5.5 && hit.impulse > least && hud.includes('last hit'),
      `hit car ${hit.other} at ${hit.speed.toFixed(2)} m/s (4-5.5 expected), impulse ${hit.impulse.toFixed(0)} N s (over ${least.toFixed(0)} expected); HUD ${hud.includes('last hit') ? 'shows it' : 'does not show it'}`);
  });

  // 15. Wheel discs from a file and from the panel (scenarios/kerb.toml: "rays" on the
  // project's cast, "discs" on `readings = "wheel_disc"`): the discs car's model has R1
  // as RC_GROUND_WHEEL_DISC (2) and the rays car's the cast (0); picking the discs model
  // ticks the "wheel discs" box and the HUD says so; the car rests on wheels that carry
  // its weight (1 %, on level ground a disc meets it where a ray does); unticking the box
  // puts that model back on the cast and leaves the other model alone.
  await checking('wheel discs come from a file and go with the panel\'s box', async () => {
    await page.goto(`${url}?scenario=test-kerb.json`);
    await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
    await waitSimTime(page, 1.0);
    const r1 = () => page.evaluate(() => [0, 1].map((m) => (window as any).rollcage.world.modelParams(m).u32[2] as number));
    const before = await r1();
    await pick(page, 'edits model', '1: discs');
    const box = await shown(page, 'wheel discs (kerbs)');
    const hud = await page.locator('#hud').textContent() ?? '';
    const discs = await page.evaluate(() => (window as any).rollcage.car(1)) as { load: number };
    const file = JSON.parse(readFileSync(join(root, 'test-kerb.json'), 'utf8')) as { vehicles: { params_f64: number[] }[] };
    const weight = file.vehicles[1].params_f64[0] * 9.80665;
    await control(page, 'wheel discs (kerbs)').locator('input').click();
    const after = await r1();
    check('wheel discs come from a file and go with the panel\'s box',
      before.join() === '0,2' && box === 'true' && hud.includes('wheels: discs') && Math.abs(discs.load / weight - 1) < 0.01 && after.join() === '0,0',
      `R1 of the two models ${before.join(', ')} (0, 2 expected); box ${box}; HUD ${hud.includes('wheels: discs') ? 'says discs' : 'does not say discs'}; ` +
      `discs car's load ${(discs.load / weight).toFixed(4)} m g; after unticking ${after.join(', ')} (0, 0 expected)`);
  });

  // 16. The rangefinder fan (view panel): on flat ground each of its 9 rays, from the
  // centre of mass 6 degrees down, meets the ground where the car's height over the
  // sine of the ray's dip in the world puts it (the ray turned by the car's quaternion:
  // 1 mm), and the HUD shows the middle ray's reading.
  await checking('the rangefinder fan reads the ground where geometry puts it', async () => {
    await page.goto(url);
    await page.waitForFunction(() => (window as any).rollcage?.frames() > 5, null, { timeout: 30_000 });
    await pick(page, 'scene', 'flat');
    await waitSimTime(page, 1.0);
    await control(page, 'rangefinder fan (40 m)').locator('input').click();
    await frames(page, 3);
    const got = await page.evaluate(() => {
      const r = (window as any).rollcage, s = Array.from(r.world.state(0) as Float64Array).slice(0, 7);
      return { fan: Array.from(r.fan() as number[]), s };
    });
    const [x, y, z, w] = got.s.slice(3, 7), dip = (6 * Math.PI) / 180;
    const errs = got.fan.map((d, k) => {
      const yaw = ((-40 + 10 * k) * Math.PI) / 180;
      const v = [Math.cos(yaw) * Math.cos(dip), Math.sin(yaw) * Math.cos(dip), -Math.sin(dip)];
      const t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])];
      const uz = v[2] + w * t[2] + (x * t[1] - y * t[0]);
      return Math.abs(d - got.s[2] / -uz);
    });
    const hud = await page.locator('#hud').textContent() ?? '';
    check('the rangefinder fan reads the ground where geometry puts it',
      got.fan.length === 9 && Math.max(...errs) < 1e-3 && hud.includes(`ahead ${got.fan[4].toFixed(1)} m`),
      `readings ${got.fan.map((d) => d.toFixed(3)).join(', ')} m; largest error ${Math.max(...errs).toExponential(1)} m (1 mm allowed); ` +
      `HUD ${hud.includes('ahead') ? 'shows the ray ahead' : 'does not show it'}`);
  });

  check('no console errors', errors.length === 0, errors.length ? errors.slice(0, 5).join(' | ') : 'none');
} catch (e) {
  check('browser test ran to the end', false, String(e));
} finally {
  await context.close();
  server.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`browser test took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
