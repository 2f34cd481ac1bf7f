// The golden hashes of the canonical runs, computed by the wasm build under Node: each
// run (scene, car, start, control schedule) executes inside the module through
// rc_canonical_run_hash and must give exactly the bit_hash that
// crates/rollcage/tests/golden.json pins for the native debug and release builds.
// argv: the .wasm, then golden.json.
import { readFileSync } from 'node:fs';
import { Sim, STATE } from '../src/rollcage';

const [wasmPath, goldenPath] = process.argv.slice(2);
const golden = JSON.parse(readFileSync(goldenPath, 'utf8')) as { runs: { name: string; hash: string; why: string }[] };
const sim = await Sim.load(readFileSync(wasmPath));
const ex = sim.ex;
const n: number = ex.rc_canonical_run_count();
let passed = 0, failed = 0;
if (n !== golden.runs.length) {
  console.log(`FAIL the wasm build has ${n} canonical runs, golden.json lists ${golden.runs.length}`);
  failed++;
}
const p = sim.scratchPtr;
for (let i = 0; i < Math.min(n, golden.runs.length); i++) {
  const name = sim.cstr(ex.rc_canonical_run_name(i));
  const want = golden.runs[i];
  const t0 = performance.now();
  sim.check(ex.rc_canonical_run_hash(i, p), `canonical run ${i}`);
  const ms = performance.now() - t0;
  const got = '0x' + new BigUint64Array(sim.buffer, p, 1)[0].toString(16).padStart(16, '0');
  if (name === want.name && got === want.hash) {
    console.log(`ok   ${name}: ${got} in wasm (${ms.toFixed(0)} ms)`);
    passed++;
  } else {
    console.log(`FAIL ${name}: wasm ${got}, golden ${want.name} ${want.hash}`);
    failed++;
  }
}
// The check can fail: an index past the end is refused with its code.
const past = ex.rc_canonical_run_hash(n, p);
if (past === 8) passed++; else { console.log(`FAIL run ${n} past the end gave status ${past}, expected 8`); failed++; }
// The browser build has no threads: more than one is refused by code, never a trap, and
// the world keeps stepping on its one thread.
{
  const w = sim.createWorld('flat');
  const two = ex.rc_world_set_threads(w.handle, 2);
  const why = sim.cstr(ex.rc_last_error_message());
  const one = ex.rc_world_set_threads(w.handle, 1);
  const step = ex.rc_world_step(w.handle, 1 / 240, 4);
  if (two === 4 && one === 0 && step === 0) {
    console.log(`ok   rc_world_set_threads(2) refused in wasm: ${why}`);
    passed++;
  } else {
    console.log(`FAIL rc_world_set_threads in wasm: 2 -> ${two}, 1 -> ${one}, step -> ${step}`);
    failed++;
  }
  w.destroy();
}
// World.save / restore in wasm: 2 s of driving, a save, 1 s more, a restore, the same
// 1 s again: the same bits. A changed byte is refused and changes nothing.
{
  const w = sim.createWorld('hills');
  w.setVehicleCount(2);
  w.place(1, 12, 0, 0.5);
  for (const i of [0, 1]) w.setControls(i, { throttle: 0.6, brake: 0, steer: i ? 0.3 : -0.2, handbrake: 0, reverse: false });
  w.step(1 / 240, 480);
  const saved = [w.save(0), w.save(1)];
  w.step(1 / 240, 240);
  const straight = w.hash();
  saved.forEach((b, i) => w.restore(i, b));
  w.step(1 / 240, 240);
  const again = w.hash();
  const bad = saved[0].slice();
  bad[bad.length >> 1] ^= 1;
  let refused = '';
  try { w.restore(0, bad); } catch (e) { refused = String(e); }
  const unchanged = w.hash() === again;
  if (again === straight && saved[0].length === 1222 && refused.includes('INVALID_SNAPSHOT') && unchanged) {
    console.log(`ok   save/restore in wasm continues bit for bit (${straight}); a changed byte is refused: ${refused.slice(0, 60)}...`);
    passed++;
  } else {
    console.log(`FAIL save/restore in wasm: ${straight} vs ${again}, ${saved[0].length} bytes, refused "${refused}", unchanged ${unchanged}`);
    failed++;
  }
  w.destroy();
}
// Vehicle contact in wasm: car 0 drives into car 1, standing 8 m ahead (3 m between the
// boxes); both report contact points, car 1 is pushed, and car 0 stays behind it by
// about the boxes' length (4.885 m for the sedan, less 0.15 m of spring give).
{
  const w = sim.createWorld('flat');
  w.setVehicleCount(2);
  w.place(1, 8, 0, 0);
  const off = w.vehicleContact();
  w.setVehicleContact(true);
  w.setControls(0, { throttle: 1, brake: 0, steer: 0, handbrake: 0, reverse: false });
  const touched = [false, false];
  for (let k = 0; k < 720; k++) {
    w.step(1 / 240, 1);
    for (const i of [0, 1]) touched[i] ||= w.contactPoints(i) > 0;
  }
  const [x0, x1] = [w.state(0)[STATE.position], w.state(1)[STATE.position]];
  if (!off && w.vehicleContact() && touched[0] && touched[1] && x1 > 8.5 && x1 - x0 > 4.885 - 0.15) {
    console.log(`ok   vehicle contact in wasm: car 1 pushed to x = ${x1.toFixed(2)} m, car 0 ${(x1 - x0).toFixed(3)} m behind`);
    passed++;
  } else {
    console.log(`FAIL vehicle contact in wasm: off at first ${!off}, touched ${touched}, x0 ${x0}, x1 ${x1}`);
    failed++;
  }
  w.destroy();
}
console.log(`${passed} passed, ${failed} failed`);
if (failed) process.exit(1);
