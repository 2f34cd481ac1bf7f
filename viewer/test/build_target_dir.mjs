// `make run` with CARGO_TARGET_DIR set (a shared build cache, an IDE's own target dir):
// cargo writes the wasm under that folder, and viewer/build.mjs must take it from there
// rather than stop with "missing target/...: run scripts/build-wasm.sh first" right
// after that script ran. Builds the page from a copy of the wasm under a temporary
// target dir, given relative to the repository root as cargo would resolve it, and
// checks the page got that copy. `node viewer/test/build_target_dir.mjs WASM`, run by
// `make wasm-test` (a few seconds: one esbuild of the page).
import { spawnSync } from 'node:child_process';
import { copyFileSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';

const viewer = join(dirname(fileURLToPath(import.meta.url)), '..');
const repo = join(viewer, '..');
const wasm = process.argv[2];
if (!wasm) { console.error('usage: node build_target_dir.mjs path/to/rollcage_ffi.wasm'); process.exit(2); }
mkdirSync(join(viewer, 'dist-test'), { recursive: true });
const tmp = mkdtempSync(join(viewer, 'dist-test/target-')); // ignored by git, like dist-test/
let ok = false;
try {
  const out = join(tmp, 'wasm32-unknown-unknown/wasm-release');
  mkdirSync(out, { recursive: true });
  copyFileSync(wasm, join(out, 'rollcage_ffi.wasm'));
  const r = spawnSync(process.execPath, ['build.mjs'], {
    cwd: viewer, encoding: 'utf8', env: { ...process.env, CARGO_TARGET_DIR: relative(repo, tmp) },
  });
  const same = r.status === 0 && Buffer.compare(readFileSync(join(viewer, 'dist/rollcage.wasm')), readFileSync(wasm)) === 0;
  ok = same;
  console.log(`${ok ? 'ok  ' : 'FAIL'} the page takes the wasm from $CARGO_TARGET_DIR: status ${r.status}${r.stderr ? `, stderr ${JSON.stringify(r.stderr.trim())}` : ''}`);
} finally {
  rmSync(tmp, { recursive: true, force: true });
}
process.exit(ok ? 0 : 1);
