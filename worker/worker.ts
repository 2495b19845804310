// The solver worker (a module Web Worker): instantiates the railopt wasm from the compiled
// module the page sends in `init`, then answers requests (worker/protocol.ts) one at a time,
// in the order they arrive.

import { Dispatcher } from './dispatch';
import { loadSolver } from './load';

const dispatcher = new Dispatcher(loadSolver);
const scope = self as unknown as DedicatedWorkerGlobalScope;
let queue: Promise<void> = Promise.resolve();

scope.onmessage = (event: MessageEvent<unknown>) => {
  queue = queue.then(async () =>
    scope.postMessage(await dispatcher.handle(event.data, (id, progress) => scope.postMessage({ id, progress }))),
  );
};
