// The same scenario stepped in wasm (here, under Node) and natively (the C example,
// crates/rollcage-ffi/examples/c/drive.c, whose JSON output is argv[3]) gives the same
// state: the core uses pure-Rust libm and no FMA (crates/rollcage/tests/
// determinism_rules.rs), so the bits must match exactly, as golden.ts requires of the
// canonical runs. If they do not, the check fails and the report gives the largest
// difference. (It used to pass anything within 1e-4, the issue's bound from before the
// determinism work landed.)
import { readFileSync } from 'node:fs';
import { Sim, STATE } from '../src/rollcage';

const [wasmPath, nativePath] = process.argv.slice(2);
const native = JSON.parse(readFileSync(nativePath, 'utf8')) as { steps: number; hash: string; states: number[][] };
const sim = await Sim.load(readFileSync(wasmPath));

// Mirror of scenario() in drive.c.
const DT = 1 / 240;
const w = sim.createWorld('demo');
w.setVehicleCount(2);
w.place(0, 0, -10, 0, 0);
w.place(1, 0, 40, Math.PI / 2, 0);
const corners = [[0, 20], [0, 60], [-45, 60], [-45, 20], [0, 20]];
const path: number[] = [];
for (let s = 0; s < 4; s++) {
  const [x0, y0] = corners[s], [x1, y1] = corners[s + 1];
  const len = Math.abs(x1 - x0) + Math.abs(y1 - y0);
  for (let d = 0; d < len; d += 5) path.push(x0 + Math.sign(x1 - x0) * d, y0 + Math.sign(y1 - y0) * d);
}
w.setAutopilot(1, 1, path, 12);
const c = { throttle: 0, brake: 0, steer: 0, handbrake: 0, reverse: false };
w.step(DT, 240);
w.setControls(0, { ...c, throttle: 1 });
w.step(DT, 960);
w.setControls(0, { ...c, throttle: 0.3, steer: 0.5 });
w.step(DT, 240);
w.setControls(0, { ...c, brake: 1 });
w.step(DT, 240);

const hash = w.hash();
let maxDiff = 0, worst = '';
for (let k = 0; k < 2; k++) {
  const s = w.state(k);
  if (native.states[k].length !== STATE.size) throw new Error(`native state has ${native.states[k].length} doubles, expected ${STATE.size}`);
  for (let i = 0; i < STATE.size; i++) {
    const d = Math.abs(s[i] - native.states[k][i]);
    if (!(d <= maxDiff)) { maxDiff = d; worst = `car ${k} field ${i}: wasm ${s[i]} native ${native.states[k][i]}`; }
  }
}
const exact = hash === native.hash;
console.log(`determinism: ${native.steps} steps, 2 cars on demo; wasm hash ${hash}, native hash ${native.hash}: ${exact ? 'bit-identical' : 'DIFFERENT'}; max |difference| of the state = ${maxDiff}${worst ? ` (${worst})` : ''}`);
if (!exact) {
  console.log('0 passed, 1 failed');
  process.exit(1);
}
console.log('1 passed, 0 failed');
