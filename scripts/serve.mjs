// A small static file server for dist/ on 127.0.0.1 (module workers and WebAssembly streaming
// compilation need http://, not file://, and .wasm must be served as application/wasm).
// Used by `npm start` and by the browser tests.

import { createReadStream, statSync } from 'node:fs';
import { createServer } from 'node:http';
import path from 'node:path';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
};

function fileFor(root, url) {
  let pathname;
  try {
    pathname = decodeURIComponent(new URL(url, 'http://127.0.0.1').pathname);
  } catch {
    return null;
  }
  const file = path.resolve(root, '.' + pathname);
  if (file !== root && !file.startsWith(root + path.sep)) return null;
  try {
    const stat = statSync(file);
    if (stat.isDirectory()) return fileFor(root, path.posix.join(pathname, 'index.html'));
    return stat.isFile() ? file : null;
  } catch {
    return null;
  }
}

/**
 * Serves `root` on 127.0.0.1:`port` (0: any free port; a busy port is retried upwards up to
 * 20 times). Resolves with `{ server, url }`.
 */
export function serveStatic(root, port = 0) {
  const base = path.resolve(root);
  const server = createServer((request, response) => {
    const file = request.method === 'GET' || request.method === 'HEAD' ? fileFor(base, request.url) : null;
    if (!file) {
      response.writeHead(404, { 'content-type': 'text/plain; charset=utf-8' });
      response.end('not found\n');
      return;
    }
    response.writeHead(200, {
      'content-type': TYPES[path.extname(file)] ?? 'application/octet-stream',
      'cache-control': 'no-cache',
    });
    if (request.method === 'HEAD') response.end();
    else createReadStream(file).pipe(response);
  });
  return new Promise((resolve, reject) => {
    let attempt = 0;
    const listen = (p) => server.listen(p, '127.0.0.1');
    server.on('error', (error) => {
      if (error.code === 'EADDRINUSE' && port !== 0 && attempt < 20) {
        attempt += 1;
        listen(port + attempt);
      } else reject(error);
    });
    server.on('listening', () => {
      const { port: bound } = server.address();
      resolve({ server, url: `http://127.0.0.1:${bound}/` });
    });
    listen(port);
  });
}
