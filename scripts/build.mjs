// `npm run build`: set-up, then the wasm crate and the page, into dist/ (a static folder that
// any static host serves: relative URLs only, the .wasm as a plain asset).
//   1. cargo build --release --target wasm32-unknown-unknown -p railopt --lib
//   2. wasm-bindgen --target web  →  worker/pkg/ (gitignored; imported by worker/worker.ts)
//   3. wasm-opt -O3 (npm binaryen) on worker/pkg/railopt_bg.wasm, in place: smaller and a few
//      per cent faster; Binaryen does not reassociate or fuse floating-point operations, so the
//      numbers stay those of the native build (scripts/bench_wasm.sh prints the channels' hash)
//   4. tsc --noEmit (type-check web/, worker/, tests/), then vite build  →  dist/

import { existsSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { ROOT, StepError, fail, heading, run } from './lib.mjs';
import { setup } from './setup.mjs';

export const WASM_OUT = path.join(ROOT, 'worker', 'pkg');
export const DIST = path.join(ROOT, 'dist');
const BIN = path.join(ROOT, 'node_modules', '.bin');

/** The features rustc 1.8x enables for wasm32-unknown-unknown (`rustc --print cfg`). */
export const WASM_OPT_FEATURES = [
  '--enable-bulk-memory', '--enable-multivalue', '--enable-mutable-globals',
  '--enable-nontrapping-float-to-int', '--enable-reference-types', '--enable-sign-ext',
];

/** Optimises a wasm-bindgen output module in place with Binaryen's wasm-opt -O3. */
export async function optimiseWasm(file) {
  await run(path.join(BIN, 'wasm-opt'), ['-O3', ...WASM_OPT_FEATURES, file, '-o', file], { label: 'wasm-opt -O3' });
}

export async function buildWasm() {
  heading('wasm: cargo build (release, wasm32) + wasm-bindgen --target web + wasm-opt -O3');
  await run('cargo', ['build', '--release', '--target', 'wasm32-unknown-unknown', '-p', 'railopt', '--lib'], {
    label: 'building the wasm crate',
  });
  const wasm = path.join(ROOT, 'target', 'wasm32-unknown-unknown', 'release', 'railopt.wasm');
  if (!existsSync(wasm)) throw new StepError(`cargo finished but ${wasm} is missing`);
  await run('wasm-bindgen', ['--target', 'web', '--out-dir', WASM_OUT, '--out-name', 'railopt', wasm], {
    label: 'wasm-bindgen',
  });
  await optimiseWasm(path.join(WASM_OUT, 'railopt_bg.wasm'));
}

export async function buildPage() {
  heading('page: tsc --noEmit, vite build → dist/');
  await run(path.join(BIN, 'tsc'), ['--noEmit', '-p', 'tsconfig.json'], { label: 'type-checking the TypeScript' });
  await run(path.join(BIN, 'vite'), ['build', '--logLevel', 'warn'], { label: 'vite build' });
  console.log(`✓ page built in ${path.relative(ROOT, DIST)}/`);
}

export async function build() {
  await buildWasm();
  await buildPage();
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  try {
    await setup();
    await build();
  } catch (error) {
    fail(error);
  }
}
