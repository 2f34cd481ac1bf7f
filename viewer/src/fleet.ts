// The many-cars mode: three closed rectangular loops on the demo scene (a long one in
// the south, one crossing the ice patch, one over the north-east hills; all clear of
// the slope's plateau and the bank), a point every 2 m, cars spread evenly over them. Mirrored in
// crates/rollcage-ffi/examples/bench_step.rs so wasm and native bench the same work.
// A ground too small for them (a scenario file's) gets loops fitted inside it (fleetLoops).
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

/** The loops keep this far (m) inside the ground's extent. */
const EDGE = 5;
/** Insets (m) from the extent of the loops drawn for a ground the demo's do not fit. */
const INSETS = [8, 20, 32];

/** The loops for a ground of extent [x0, y0, x1, y1] (m): the demo's LOOPS where they fit
 * inside it, EDGE m clear of its edge (every built-in scene: their grounds reach +-120 m
 * or more); else, for a smaller ground (a scenario file's may be 150 m square),
 * rectangles inset 8, 20 and 32 m from its edge, those at least 20 m a side, or one loop
 * round its centre on a ground too small for any. */
export function fleetLoops([x0, y0, x1, y1]: number[]): number[][] {
  const inside = ([a, b, c, d]: number[]) => a >= x0 + EDGE && b >= y0 + EDGE && c <= x1 - EDGE && d <= y1 - EDGE;
  if (LOOPS.every(inside)) return LOOPS;
  const loops = INSETS.map((k) => [x0 + k, y0 + k, x1 - k, y1 - k]).filter(([a, b, c, d]) => c - a >= 20 && d - b >= 20);
  if (loops.length > 0) return loops;
  const [cx, cy, hx, hy] = [(x0 + x1) / 2, (y0 + y1) / 2, Math.max(2, (x1 - x0) / 4), Math.max(2, (y1 - y0) / 4)];
  return [[cx - hx, cy - hy, cx + hx, cy + hy]];
}

/** Makes `n` cars (car 0 stays the player's) spread over `loops` (the demo's unless
 * given), on autopilot. */
export function spawnFleet(w: World, n: number, loops: number[][] = LOOPS): void {
  w.setVehicleCount(n);
  const perLoop = Math.ceil((n - 1) / loops.length);
  let car = 1;
  for (const rect of loops) {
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
