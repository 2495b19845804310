// The page's side of the worker protocol (worker/protocol.ts): typed calls that resolve with the
// result or reject with a SolverError carrying the worker's message. A worker that dies or sends
// something unreadable rejects every pending call, so no promise is left hanging.

import { isProgress, type Method, type Params, type Request, type Response, type Result } from '../worker/protocol';

/** The part of a Worker the client uses (a real Worker, or a stand-in in unit tests). */
export interface WorkerPort {
  postMessage(message: unknown, transfer?: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: MessageEvent) => void): void;
  addEventListener(type: 'error', listener: (event: ErrorEvent) => void): void;
  addEventListener(type: 'messageerror', listener: (event: MessageEvent) => void): void;
  terminate(): void;
}

export class SolverError extends Error {
  constructor(
    readonly method: string,
    message: string,
    /** The worker itself failed (crashed, could not load, was stopped), not the request. */
    readonly workerFailed = false,
  ) {
    super(message);
    this.name = 'SolverError';
  }
}

interface Pending {
  method: string;
  onProgress?: (fraction: number) => void;
  resolve: (value: unknown) => void;
  reject: (error: SolverError) => void;
}

export class SolverClient {
  private nextId = 1;
  private readonly pending = new Map<number, Pending>();
  private broken: SolverError | null = null;

  constructor(private readonly worker: WorkerPort) {
    worker.addEventListener('message', (event: MessageEvent) => this.receive(event.data));
    worker.addEventListener('error', (event: ErrorEvent) => {
      event.preventDefault?.();
      this.breakAll(`the solver worker failed: ${event.message || 'could not be loaded'}`);
    });
    worker.addEventListener('messageerror', () => this.breakAll('the solver worker sent an unreadable message'));
  }

  /** Starts a worker from a compiled module and waits until it has instantiated it. */
  static async start(worker: WorkerPort, module: WebAssembly.Module): Promise<{ client: SolverClient; version: string }> {
    const client = new SolverClient(worker);
    const { version } = await client.call('init', { module });
    return { client, version };
  }

  /** Sends one request; `onProgress` receives the worker's progress messages for it (0..1). */
  call<M extends Method>(method: M, params: Params<M>, onProgress?: (fraction: number) => void): Promise<Result<M>> {
    if (this.broken) return Promise.reject(this.broken);
    const id = this.nextId;
    this.nextId += 1;
    return new Promise<Result<M>>((resolve, reject) => {
      this.pending.set(id, { method, onProgress, resolve: resolve as (value: unknown) => void, reject });
      const request: Request<M> = { id, method, params };
      this.worker.postMessage(request);
    });
  }

  terminate(): void {
    this.worker.terminate();
    this.breakAll('the solver worker was stopped');
  }

  private receive(data: unknown): void {
    if (isProgress(data)) {
      this.pending.get(data.id)?.onProgress?.(data.progress);
      return;
    }
    const response = data as Response;
    const entry = typeof response?.id === 'number' ? this.pending.get(response.id) : undefined;
    if (!entry) {
      this.breakAll(`the solver worker sent a reply to no request: ${JSON.stringify(data)?.slice(0, 200)}`);
      return;
    }
    this.pending.delete(response.id);
    if (response.ok) entry.resolve(response.result);
    else entry.reject(new SolverError(response.error.method, response.error.message));
  }

  private breakAll(message: string): void {
    this.broken ??= new SolverError('worker', message, true);
    for (const entry of this.pending.values()) entry.reject(new SolverError(entry.method, message, true));
    this.pending.clear();
  }
}
