// The golden hashes of the canonical runs, computed by the wasm build under Node: each
// run (scene, car, start, control schedule) executes inside the module through
// rc_canonical_run_hash and must give exactly the bit_hash that
// crates/rollcage/tests/golden.json pins for the native debug and release builds.
// argv: the .wasm, then golden.json.
import { readFileSync } from 'node:fs';
import { Sim } from '../src/rollcage';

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
console.log(`${passed} passed, ${failed} failed`);
if (failed) process.exit(1);
