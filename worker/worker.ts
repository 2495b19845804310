// The solver worker (a module Web Worker): instantiates the railopt wasm from the compiled
// module the page sends in `init`, then answers requests (worker/protocol.ts) one by one.

import initWasm, * as wasm from './pkg/railopt.js';
import { Dispatcher, type SolverApi } from './dispatch';

const REQUIRED: (keyof SolverApi)[] = [
  'solver_version',
  'default_study',
  'scenario_study',
  'validate_study',
  'track_summary',
  'track_samples',
];

async function load(module: WebAssembly.Module): Promise<SolverApi> {
  await initWasm({ module_or_path: module });
  const exports = wasm as unknown as Record<string, unknown>;
  const missing = REQUIRED.filter((name) => typeof exports[name] !== 'function');
  if (missing.length > 0) {
    throw new Error(`the loaded solver lacks ${missing.join(', ')} (wasm older than this page)`);
  }
  return exports as unknown as SolverApi;
}

const dispatcher = new Dispatcher(load);
const scope = self as unknown as DedicatedWorkerGlobalScope;
let queue: Promise<void> = Promise.resolve();

scope.onmessage = (event: MessageEvent<unknown>) => {
  queue = queue.then(async () => scope.postMessage(await dispatcher.handle(event.data)));
};
