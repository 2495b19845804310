// Vite builds the page from web/ into dist/. `base: './'` keeps every URL relative, so dist/ works
// from any folder of any static host. The worker (worker/worker.ts) is bundled as an ES module
// worker through `new Worker(new URL('../worker/worker.ts', import.meta.url), { type: 'module' })`;
// the wasm (worker/pkg/railopt_bg.wasm, made by scripts/build.mjs) is emitted as a plain asset.
import { defineConfig } from 'vite';

export default defineConfig({
  root: 'web',
  base: './',
  publicDir: false,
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
