// Builds the page into dist/ (index.html, main.js, rollcage.wasm) and the Node-side
// tests into dist-test/. The wasm comes from scripts/build-wasm.sh.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, existsSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
// Where cargo put it: under $CARGO_TARGET_DIR when that is set (relative to the
// repository root, where scripts/build-wasm.sh runs cargo), else under target/.
const targetDir = resolve(here, '..', process.env.CARGO_TARGET_DIR || 'target');
const wasm = join(targetDir, 'wasm32-unknown-unknown/wasm-release/rollcage_ffi.wasm');
if (!existsSync(wasm)) {
  console.error(`missing ${wasm}: run scripts/build-wasm.sh first`);
  process.exit(1);
}
mkdirSync(join(here, 'dist'), { recursive: true });
copyFileSync(wasm, join(here, 'dist/rollcage.wasm'));
copyFileSync(join(here, 'index.html'), join(here, 'dist/index.html'));
await build({
  entryPoints: [join(here, 'src/main.ts')], bundle: true, format: 'esm', target: 'es2022',
  outfile: join(here, 'dist/main.js'), sourcemap: true, logLevel: 'warning', minify: true,
});
await build({
  entryPoints: ['determinism', 'golden', 'bench', 'browser'].map((n) => join(here, `test/${n}.ts`)),
  bundle: true, platform: 'node', format: 'esm', target: 'node20', outdir: join(here, 'dist-test'),
  outExtension: { '.js': '.mjs' }, logLevel: 'warning', packages: 'external',
});
console.log('viewer built: dist/ and dist-test/');
