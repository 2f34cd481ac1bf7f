// `node viewer/serve.mjs [port]` as `make run` starts it: a port that is taken (a second
// `make run`, another server) or a port that is not a number ends it with one line on
// stderr that says so and what to do, and a non-zero status, not a Node stack trace.
// Run by `make wasm-test` (about a second).
import { spawnSync } from 'node:child_process';
import { createServer } from 'node:net';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const serveJs = join(dirname(fileURLToPath(import.meta.url)), '../serve.mjs');
let failed = 0;
function check(name, ok, detail) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}: ${detail}`);
  if (!ok) failed++;
}
const run = (...args) => spawnSync(process.execPath, [serveJs, ...args], { encoding: 'utf8', timeout: 10_000 });
const oneLine = (r) => r.stderr.trim().split('\n').length === 1 && !/\n\s+at |node:events|throw er/.test(r.stderr);

const busy = createServer();
await new Promise((resolve) => busy.listen(0, '127.0.0.1', resolve));
const port = String(busy.address().port);
const taken = run(port);
check('a taken port', taken.status === 1 && oneLine(taken) && taken.stderr.includes(`port ${port} is in use`),
  `status ${taken.status}, stderr ${JSON.stringify(taken.stderr.trim())}`);
busy.close();

for (const bad of ['eighty', '-1', '70000', '80.5']) {
  const r = run(bad);
  check(`port ${bad}`, r.status === 2 && oneLine(r) && r.stderr.includes('port'),
    `status ${r.status}, stderr ${JSON.stringify(r.stderr.trim())}`);
}
process.exit(failed ? 1 : 0);
