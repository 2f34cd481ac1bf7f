// A tiny static server for dist/ (wasm needs the application/wasm MIME type).
// `node serve.mjs [port]` serves on http://127.0.0.1:8080 by default (`make run PORT=N`).
// A port that is taken or not a port ends it with one line on stderr (status 1 or 2).
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { extname, join, normalize, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.wasm': 'application/wasm', '.map': 'application/json', '.css': 'text/css',
  '.png': 'image/png', '.json': 'application/json',
};

export function serve(root, port = 8080, host = '127.0.0.1') {
  const server = createServer(async (req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const file = normalize(join(root, path === '/' ? 'index.html' : path));
    if (!file.startsWith(normalize(root))) { res.writeHead(403).end(); return; }
    try {
      const body = await readFile(file);
      res.writeHead(200, { 'content-type': TYPES[extname(file)] ?? 'application/octet-stream', 'cache-control': 'no-store' });
      res.end(body);
    } catch {
      res.writeHead(404).end('not found');
    }
  });
  // A failed listen (the port is taken) rejects instead of throwing an unhandled
  // 'error' event with a stack trace.
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => { server.off('error', reject); resolve(server); });
  });
}

if (process.argv[1]?.endsWith('serve.mjs')) {
  const root = join(dirname(fileURLToPath(import.meta.url)), 'dist');
  const arg = process.argv[2] ?? '8080';
  const port = /^[0-9]+$/.test(arg) ? Number(arg) : NaN;
  if (!(port >= 1 && port <= 65535)) {
    console.error(`rollcage viewer: port \`${arg}\` is not a port number (1-65535)`);
    process.exit(2);
  }
  try {
    await serve(root, port);
  } catch (e) {
    const why = e?.code === 'EADDRINUSE'
      ? `port ${port} is in use (another \`make run\`?): stop it, or serve on another port with \`make run PORT=8081\``
      : `cannot serve on 127.0.0.1:${port}: ${e?.message ?? e}`;
    console.error(`rollcage viewer: ${why}`);
    process.exit(1);
  }
  console.log(`rollcage viewer: http://127.0.0.1:${port}/  (Ctrl-C to stop)`);
}
