// A pool of solver workers (issue 7 §2): one request in flight per worker — for a study, one
// design point per worker — queued in the order they are submitted. Every worker is started from
// the one compiled WebAssembly.Module the page holds, when the pool first needs it (a pool
// costs nothing until its first task). A worker that crashes rejects its task
// with the worker's message and is replaced, so the study goes on; `cancelAll` terminates the
// busy workers (a wasm run cannot be interrupted any other way), rejects their tasks and queued
// tasks with a CancelledError and starts fresh workers in their place.

import type { Method, Params, Result } from '../worker/protocol';
import { SolverClient, SolverError, type WorkerPort } from './solver';

/** Rejection of a task that was cancelled before it finished. */
export class CancelledError extends Error {
  constructor(readonly label: string) {
    super(`${label}: cancelled`);
    this.name = 'CancelledError';
  }
}

/** What one worker is doing, for the progress view. */
export interface SlotState {
  index: number;
  /** The label of the task in flight (e.g. "x = [1.2e6, …]"), or null when idle. */
  label: string | null;
  /** Share of the task done, 0..1 (the worker's progress messages). */
  progress: number;
  /** Tasks this slot finished since the pool started. */
  done: number;
  /** Workers this slot started (1 + replacements after crashes and cancels). */
  generation: number;
}

export interface TaskOptions {
  label: string;
  onProgress?: (fraction: number) => void;
}

interface Task {
  method: Method;
  params: unknown;
  options: TaskOptions;
  resolve: (value: unknown) => void;
  reject: (error: Error) => void;
}

interface Slot {
  state: SlotState;
  /** The slot's worker, started by its first task (null until then). */
  client: Promise<SolverClient> | null;
  task: Task | null;
}

export type WorkerFactory = () => WorkerPort;

export class WorkerPool {
  private readonly slots: Slot[] = [];
  private readonly queue: Task[] = [];
  private readonly listeners = new Set<() => void>();
  private disposed = false;

  constructor(
    private readonly factory: WorkerFactory,
    private readonly module: WebAssembly.Module,
    size: number,
  ) {
    const workers = Math.max(1, Math.floor(size));
    for (let index = 0; index < workers; index += 1) {
      this.slots.push({ state: { index, label: null, progress: 0, done: 0, generation: 1 }, client: null, task: null });
    }
  }

  /** The default pool size: the machine's cores less one, at least one. */
  static defaultSize(cores: number | undefined = globalThis.navigator?.hardwareConcurrency): number {
    return Math.max(1, Math.floor((cores ?? 2) - 1));
  }

  get size(): number {
    return this.slots.length;
  }

  /** Tasks waiting for a free worker. */
  get queued(): number {
    return this.queue.length;
  }

  /** Tasks in flight. */
  get busy(): number {
    return this.slots.filter((slot) => slot.task !== null).length;
  }

  states(): SlotState[] {
    return this.slots.map((slot) => ({ ...slot.state }));
  }

  /** Calls `listener` whenever a slot starts, progresses or finishes a task. */
  onChange(listener: () => void): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** Queues one request; it runs on the first free worker. */
  run<M extends Method>(method: M, params: Params<M>, options: TaskOptions): Promise<Result<M>> {
    if (this.disposed) return Promise.reject(new CancelledError(options.label));
    return new Promise<Result<M>>((resolve, reject) => {
      this.queue.push({ method, params, options, resolve: resolve as (value: unknown) => void, reject });
      this.pump();
    });
  }

  /** Terminates every busy worker and drops the queue; their tasks reject with CancelledError. */
  cancelAll(): void {
    for (const task of this.queue.splice(0)) task.reject(new CancelledError(task.options.label));
    for (const slot of this.slots) {
      if (slot.task) this.replace(slot, new CancelledError(slot.task.options.label));
    }
    this.changed();
  }

  /** Stops every worker for good. */
  dispose(): void {
    this.cancelAll();
    this.disposed = true;
    for (const slot of this.slots) void slot.client?.then((client) => client.terminate(), () => undefined);
  }

  private start(): Promise<SolverClient> {
    const started = SolverClient.start(this.factory(), this.module).then(({ client }) => client);
    started.catch(() => undefined); // reported through the first task that uses it
    return started;
  }

  /** Marks the slot idle. */
  private release(slot: Slot): void {
    slot.task = null;
    slot.state.label = null;
    slot.state.progress = 0;
  }

  private replace(slot: Slot, reason: Error): void {
    const task = slot.task;
    this.release(slot);
    void slot.client?.then((client) => client.terminate(), () => undefined);
    slot.client = this.start();
    slot.state.generation += 1;
    task?.reject(reason);
  }

  private pump(): void {
    for (const slot of this.slots) {
      if (this.queue.length === 0) break;
      if (slot.task) continue;
      const task = this.queue.shift()!;
      this.launch(slot, task);
    }
  }

  private launch(slot: Slot, task: Task): void {
    slot.task = task;
    slot.state.label = task.options.label;
    slot.state.progress = 0;
    this.changed();
    const generation = slot.state.generation;
    const current = () => slot.task === task && slot.state.generation === generation;
    slot.client ??= this.start();
    slot.client
      .then((client) =>
        client.call(task.method, task.params as Params<Method>, (fraction) => {
          if (!current()) return;
          slot.state.progress = fraction;
          task.options.onProgress?.(fraction);
          this.changed();
        }),
      )
      .then(
        (value) => {
          if (!current()) return;
          this.release(slot);
          slot.state.done += 1;
          task.resolve(value);
          this.changed();
          this.pump();
        },
        (error: unknown) => {
          if (!current()) return;
          const failure = error instanceof Error ? error : new SolverError(task.method, String(error));
          if (failure instanceof SolverError && (failure.workerFailed || failure.message.startsWith('the solver crashed'))) {
            // The worker died, never loaded or trapped (its wasm state is not to be trusted): replace
            // it, and report the task as failed.
            this.replace(slot, failure);
          } else {
            this.release(slot);
            task.reject(failure);
          }
          this.changed();
          this.pump();
        },
      );
  }

  private changed(): void {
    for (const listener of this.listeners) listener();
  }
}
