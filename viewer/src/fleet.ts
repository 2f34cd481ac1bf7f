// The many-cars mode: two closed rectangular loops around the demo scene, a point
// every 2 m, and cars spread evenly over them. Mirrored in
// crates/rollcage-ffi/examples/bench_step.rs so wasm and native bench the same work.
import type { World } from './rollcage';

/** A rectangle loop of half-size `h` about the origin, counter-clockwise, a point every 2 m. */
export function loopPath(h: number): number[] {
  const c = [[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]];
  const out: number[] = [];
  for (let s = 0; s < 4; s++) {
    const [x0, y0] = c[s], [x1, y1] = c[s + 1];
    const len = Math.abs(x1 - x0) + Math.abs(y1 - y0);
    for (let d = 0; d < len; d += 2) out.push(x0 + Math.sign(x1 - x0) * d, y0 + Math.sign(y1 - y0) * d);
  }
  return out;
}

export const LOOPS = [101, 112];
export const FLEET_SPEED = 12;

/** Makes `n` cars (car 0 stays the player's) spread over the loops, on autopilot. */
export function spawnFleet(w: World, n: number): void {
  w.setVehicleCount(n);
  const perLoop = Math.ceil((n - 1) / LOOPS.length);
  let car = 1;
  for (const h of LOOPS) {
    const path = loopPath(h);
    const pts = path.length / 2;
    const first = car;
    for (let k = 0; k < perLoop && car < n; k++, car++) {
      const p = Math.floor((k * pts) / perLoop);
      const q = (p + 1) % pts;
      const yaw = Math.atan2(path[2 * q + 1] - path[2 * p + 1], path[2 * q] - path[2 * p]);
      w.place(car, path[2 * p], path[2 * p + 1], yaw, 0);
    }
    if (car > first) w.setAutopilot(first, car - first, path, FLEET_SPEED);
  }
}
