// Step cost per vehicle in wasm (Node's V8, the engine of Chromium): 200 cars on the
// demo scene, the same work as crates/rollcage-ffi/examples/bench_step.rs (compare the
// hashes). Prints ns per vehicle-step, median of 5 runs.
import { readFileSync } from 'node:fs';
import { Sim } from '../src/rollcage';
import { spawnFleet } from '../src/fleet';

const sim = await Sim.load(readFileSync(process.argv[2]));
const CARS = 200, WARM = 240, STEPS = 1200, DT = 1 / 240;
const runs: number[] = [];
let hash = '';
for (let r = 0; r < 5; r++) {
  const w = sim.createWorld('demo');
  spawnFleet(w, CARS);
  w.step(DT, WARM);
  const t0 = performance.now();
  w.step(DT, STEPS);
  runs.push(((performance.now() - t0) * 1e6) / (CARS * STEPS));
  hash = w.hash();
  w.destroy();
}
runs.sort((a, b) => a - b);
console.log(`wasm (node ${process.version}): ${runs[2].toFixed(0)} ns per vehicle-step (median of 5; ${CARS} cars x ${STEPS} steps on demo), hash ${hash}`);
