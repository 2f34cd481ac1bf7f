// The many-cars mode: three closed rectangular loops on the demo scene (a long one in
// the south, one crossing the ice patch, one over the north-east hills; all clear of
// the slope's plateau and the bank), a point every 2 m, cars spread evenly over them. Mirrored in
// crates/rollcage-ffi/examples/bench_step.rs so wasm and native bench the same work.
import type { World } from './rollcage';

/** A rectangle loop [x0, x1] x [y0, y1], counter-clockwise, a point every 2 m. */
export function loopPath([x0_, y0_, x1_, y1_]: number[]): number[] {
  const c = [[x0_, y0_], [x1_, y0_], [x1_, y1_], [x0_, y1_], [x0_, y0_]];
  const out: number[] = [];
  for (let s = 0; s < 4; s++) {
    const [x0, y0] = c[s], [x1, y1] = c[s + 1];
    const len = Math.abs(x1 - x0) + Math.abs(y1 - y0);
    for (let d = 0; d < len; d += 2) out.push(x0 + Math.sign(x1 - x0) * d, y0 + Math.sign(y1 - y0) * d);
  }
  return out;
}

export const LOOPS = [[-110, -112, 45, -2], [-95, -95, 35, -40], [25, 25, 110, 110]];
export const FLEET_SPEED = 12;

/** Makes `n` cars (car 0 stays the player's) spread over the loops, on autopilot. */
export function spawnFleet(w: World, n: number): void {
  w.setVehicleCount(n);
  const perLoop = Math.ceil((n - 1) / LOOPS.length);
  let car = 1;
  for (const rect of LOOPS) {
    const path = loopPath(rect);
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
