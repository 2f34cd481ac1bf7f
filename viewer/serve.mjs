// A tiny static server for dist/ (wasm needs the application/wasm MIME type).
// `node serve.mjs [port]` serves on http://127.0.0.1:8080 by default.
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
  return new Promise((resolve) => server.listen(port, host, () => resolve(server)));
}

if (process.argv[1]?.endsWith('serve.mjs')) {
  const root = join(dirname(fileURLToPath(import.meta.url)), 'dist');
  const port = Number(process.argv[2] ?? 8080);
  await serve(root, port);
  console.log(`rollcage viewer: http://127.0.0.1:${port}/  (Ctrl-C to stop)`);
}
