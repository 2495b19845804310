// `npm start`: set-up, build (wasm + page), then serve dist/ on http://127.0.0.1:PORT
// (PORT from the environment, default 8080; the next free port if it is taken).

import { DIST, build } from './build.mjs';
import { fail, heading } from './lib.mjs';
import { serveStatic } from './serve.mjs';
import { setup } from './setup.mjs';

try {
  await setup();
  await build();
  heading('serving dist/');
  const port = Number.parseInt(process.env.PORT ?? '8080', 10);
  const { url } = await serveStatic(DIST, Number.isFinite(port) ? port : 8080);
  console.log(`\nrailopt is running at ${url}\n(Ctrl-C to stop)`);
} catch (error) {
  fail(error);
}
