// Vite builds the page from web/ into dist/. `base: './'` keeps every URL relative, so dist/ works
// from any folder of any static host. The worker (worker/worker.ts) is bundled as an ES module
// worker through `new Worker(new URL('../worker/worker.ts', import.meta.url), { type: 'module' })`;
// the wasm (worker/pkg/railopt_bg.wasm, made by scripts/build.mjs) is emitted as a plain asset.
// Every emitted file but index.html and sw.js has a content hash in its name.
//
// The `railopt-offline` plugin writes dist/sw.js, the service worker of web/sw.js, with the list
// of every file of the build and a version (a hash of the files' names and contents), so the
// page works offline once loaded and each build gets its own cache.
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { defineConfig, type Plugin } from 'vite';

function offline(): Plugin {
  return {
    name: 'railopt-offline',
    apply: 'build',
    enforce: 'post',
    generateBundle(_options, bundle) {
      const files = Object.values(bundle)
        .map((item) => item.fileName)
        .filter((name) => name !== 'sw.js' && !name.endsWith('.map'))
        .sort();
      const hash = createHash('sha256');
      for (const item of Object.values(bundle).sort((a, b) => a.fileName.localeCompare(b.fileName))) {
        hash.update(item.fileName);
        hash.update(item.type === 'chunk' ? item.code : item.source);
      }
      const assets = ['./', ...files.map((name) => `./${name}`)];
      const template = readFileSync(path.resolve(import.meta.dirname, 'web', 'sw.js'), 'utf8');
      const source = template
        .replace('const ASSETS = __RAILOPT_ASSETS__;', `const ASSETS = ${JSON.stringify(assets)};`)
        .replace('const CACHE = `railopt-${__RAILOPT_VERSION__}`;', `const CACHE = 'railopt-${hash.digest('hex').slice(0, 16)}';`);
      if (source.includes('__RAILOPT_')) this.error('web/sw.js: the asset list or version placeholder was not replaced');
      this.emitFile({ type: 'asset', fileName: 'sw.js', source });
    },
  };
}

export default defineConfig({
  root: 'web',
  base: './',
  publicDir: false,
  plugins: [offline()],
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 2048,
  },
  worker: { format: 'es' },
  server: { host: '127.0.0.1', fs: { allow: ['..'] } },
  preview: { host: '127.0.0.1' },
});
