// The worker pool (web/pool.ts) over loopback workers with the stand-in solver (f = Σx): one
// task per worker in flight, FIFO order within a group, progress per slot, a crashed worker
// replaced while the others go on, a solver error reported without replacing the worker, cancel
// rejecting everything; the groups of the page's one pool: cancelling one group terminates only
// the workers busy with its tasks while the other group's tasks complete with their results, a
// free worker takes turns between groups; resizing (grow, shrink with busy workers retiring after
// their task, shrink then grow again) loses no task.

import { describe, expect, it } from 'vitest';
import { CancelledError, WorkerPool } from '../../web/pool';
import type { Request } from '../../worker/protocol';
import { EMPTY_MODULE, LoopbackWorker, standIn } from './loopback';

const evaluate = (x: number[]) => ({ study: '{}', x, weights: null, derive_weights: false });

/** Lets pending promise callbacks and zero-delay timers run. */
const tick = () => new Promise((resolve) => setTimeout(resolve, 0));

/** Waits (in ticks, at most 200) until `condition` holds; fails naming `what` otherwise. */
async function until(condition: () => boolean, what: string): Promise<void> {
  for (let n = 0; n < 200; n += 1) {
    if (condition()) return;
    await tick();
  }
  throw new Error(`timed out waiting for ${what}`);
}

/**
 * A loopback worker that holds every `evaluate` request until the test opens its gate (so the
 * test decides when a run ends); a terminated worker never answers.
 */
class GatedWorker extends LoopbackWorker {
  static all: GatedWorker[] = [];
  readonly held: unknown[] = [];
  terminated = false;
  constructor() {
    super(standIn);
    GatedWorker.all.push(this);
  }
  override postMessage(message: unknown): void {
    if ((message as Request).method === 'evaluate') this.held.push(message);
    else super.postMessage(message);
  }
  /** The x of the evaluation this worker holds, or null. */
  get holding(): number[] | null {
    const request = this.held[0] as Request<'evaluate'> | undefined;
    return request ? (request.params.x as number[]) : null;
  }
  /** Lets the held evaluation run (and answer). */
  open(): void {
    if (this.terminated) return;
    for (const message of this.held.splice(0)) super.postMessage(message);
  }
  override terminate(): void {
    this.terminated = true;
  }
}

/** The live gated workers holding an evaluation, by the first x value (the task's tag). */
function holding(): Map<number, GatedWorker> {
  const map = new Map<number, GatedWorker>();
  for (const worker of GatedWorker.all) if (!worker.terminated && worker.holding) map.set(worker.holding[0]!, worker);
  return map;
}

function gatedPool(size: number): WorkerPool {
  GatedWorker.all = [];
  return new WorkerPool(() => new GatedWorker(), EMPTY_MODULE, size);
}

/** Settles a promise into its value or its error, for checks after the fact. */
function settle<T>(promise: Promise<T>): { value?: T; error?: unknown; done: boolean } {
  const out: { value?: T; error?: unknown; done: boolean } = { done: false };
  promise.then(
    (value) => Object.assign(out, { value, done: true }),
    (error: unknown) => Object.assign(out, { error, done: true }),
  );
  return out;
}

describe('worker pool', () => {
  it('starts its workers with the first tasks, runs them one in flight each, and reports progress', async () => {
    const started: LoopbackWorker[] = [];
    const pool = new WorkerPool(() => {
      const worker = new LoopbackWorker(standIn);
      started.push(worker);
      return worker;
    }, EMPTY_MODULE, 2);
    expect(started).toHaveLength(0); // no worker until the first task
    const progress: number[] = [];
    let maxBusy = 0;
    pool.onChange(() => (maxBusy = Math.max(maxBusy, pool.busy)));
    const results = await Promise.all(
      [[1], [2], [3], [4], [5]].map((x) =>
        pool.run('evaluate', evaluate(x), { label: `x = ${x}`, onProgress: (p) => progress.push(p) }),
      ),
    );
    expect(results.map((r) => r.evaluation.f)).toEqual([1, 2, 3, 4, 5]);
    expect(started).toHaveLength(2);
    expect(maxBusy).toBe(2);
    // 4 chunks per run: 0.25, 0.5, 0.75, 1 for each of the 5 runs.
    expect(progress.filter((p) => p === 1)).toHaveLength(5);
    expect(pool.states().map((s) => s.done).reduce((a, b) => a + b)).toBe(5);
    expect(WorkerPool.defaultSize(8)).toBe(7);
    expect(WorkerPool.defaultSize(1)).toBe(1);
  });

  it('reports a solver error without replacing the worker, and replaces a crashed one', async () => {
    const started: LoopbackWorker[] = [];
    const pool = new WorkerPool(() => {
      const worker = new LoopbackWorker(standIn);
      started.push(worker);
      return worker;
    }, EMPTY_MODULE, 1);
    await expect(pool.run('evaluate', evaluate([-1]), { label: 'bad' })).rejects.toThrow('x[0]: -1 is outside its bounds');
    expect(started).toHaveLength(1);
    // The next task's worker dies while it runs: its request is never answered, then it errors.
    started[0]!.postMessage = () => {};
    const doomed = pool.run('evaluate', evaluate([7]), { label: 'doomed' });
    await new Promise((resolve) => setTimeout(resolve, 0));
    expect(pool.busy).toBe(1);
    started[0]!.emit('error', { message: 'out of memory', preventDefault() {} });
    await expect(doomed).rejects.toThrow('the solver worker failed: out of memory');
    expect(started).toHaveLength(2);
    const after = await pool.run('evaluate', evaluate([8]), { label: 'after' });
    expect(after.evaluation.f).toBe(8);
    expect(pool.states()[0]!.generation).toBe(2);
  });

  it('cancels the tasks in flight and queued, and goes on with fresh workers', async () => {
    let count = 0;
    const pool = new WorkerPool(() => {
      count += 1;
      const worker = new LoopbackWorker(standIn);
      worker.postMessage = () => {}; // a run that never ends
      return worker;
    }, EMPTY_MODULE, 1);
    const running = pool.run('evaluate', evaluate([1]), { label: 'long run' });
    const queued = pool.run('evaluate', evaluate([2]), { label: 'queued' });
    pool.cancelAll();
    await expect(running).rejects.toBeInstanceOf(CancelledError);
    await expect(queued).rejects.toThrow('queued: cancelled');
    expect(count).toBe(2);
    expect(pool.states()[0]!.generation).toBe(2);
    // Disposing with a task in flight rejects it and starts no worker in its place.
    const last = pool.run('evaluate', evaluate([3]), { label: 'last' });
    pool.dispose();
    await expect(last).rejects.toBeInstanceOf(CancelledError);
    expect(count).toBe(2);
    await expect(pool.run('version', {}, { label: 'late' })).rejects.toBeInstanceOf(CancelledError);
  });

  it('cancels one group only: its workers are replaced, the other group\'s tasks complete with their results', async () => {
    const pool = gatedPool(3);
    // Tags: x[0] = 1, 2, 3 for the run, 11, 12 for a preliminary study. Run 1 and 2 take two
    // workers as they come, study 1 the third; study 2 and run 3 wait.
    const run1 = settle(pool.run('evaluate', evaluate([1, 0.5]), { label: 'run 1', group: 'run' }));
    const run2 = settle(pool.run('evaluate', evaluate([2, 0.5]), { label: 'run 2', group: 'run' }));
    const study1 = settle(pool.run('evaluate', evaluate([11, 0.25]), { label: 'study 1', group: 'study' }));
    const study2 = settle(pool.run('evaluate', evaluate([12, 0.25]), { label: 'study 2', group: 'study' }));
    const run3 = settle(pool.run('evaluate', evaluate([3, 0.5]), { label: 'run 3', group: 'run' }));
    await until(() => holding().size === 3, 'three evaluations in flight');
    expect([...holding().keys()].sort((a, b) => a - b)).toEqual([1, 2, 11]);
    expect(pool.busyIn('run')).toBe(2);
    expect(pool.queuedIn('run')).toBe(1);
    expect(pool.queuedIn('study')).toBe(1);
    expect(pool.states().map((s) => s.group)).toEqual(['run', 'run', 'study']);
    const studyWorker = holding().get(11)!;
    const runWorkers = [holding().get(1)!, holding().get(2)!];

    pool.cancelGroup('run');
    await tick();
    for (const [name, task] of [['run 1 (in flight)', run1], ['run 2 (in flight)', run2], ['run 3 (queued)', run3]] as const) {
      expect(task.error, name).toBeInstanceOf(CancelledError);
    }
    expect(runWorkers.map((w) => w.terminated), 'the workers busy with the run').toEqual([true, true]);
    expect(studyWorker.terminated, 'the worker busy with the study').toBe(false);
    expect(study1.done).toBe(false);
    // A fresh worker in a cancelled slot takes the study's queued case.
    await until(() => holding().has(12), 'study 2 on a fresh worker');
    expect(pool.states().map((s) => s.generation)).toEqual([2, 2, 1]);
    expect(pool.queued).toBe(0);
    expect(GatedWorker.all).toHaveLength(5);
    for (const worker of holding().values()) worker.open();
    await until(() => study1.done && study2.done, 'the study to finish');
    // f = Σx of the stand-in: 11.25 and 12.25.
    expect(study1.value?.evaluation.f).toBe(11.25);
    expect(study2.value?.evaluation.f).toBe(12.25);
    expect(pool.busy).toBe(0);
    // cancelGroup of a group with nothing in the pool changes nothing.
    pool.cancelGroup('run');
    expect(pool.states().map((s) => s.generation)).toEqual([2, 2, 1]);
    pool.dispose();
  });

  it('gives a free worker to the group served longest ago when groups have as many in flight', async () => {
    const pool = gatedPool(1);
    const order: number[] = [];
    const done = [1, 2, 3].map((n) => pool.run('evaluate', evaluate([n]), { label: `case ${n}`, group: 'screening' }));
    done.push(pool.run('evaluate', evaluate([100]), { label: 'time histories', group: 'time histories' }));
    for (let n = 0; n < 4; n += 1) {
      await until(() => holding().size === 1, `evaluation ${n + 1} in flight`);
      const [tag, worker] = [...holding()][0]!;
      order.push(tag);
      worker.open();
      await until(() => holding().get(tag) === undefined, `evaluation ${tag} to end`);
    }
    // The time-history request comes second, not behind every queued case.
    expect(order).toEqual([1, 100, 2, 3]);
    expect((await Promise.all(done)).map((r) => r.evaluation.f)).toEqual([1, 2, 3, 100]);
    pool.dispose();
  });

  it('resizes without losing a task: busy surplus workers finish first, new slots start with their first task', async () => {
    const pool = gatedPool(3);
    const first = [1, 2, 3, 4, 5].map((n) => settle(pool.run('evaluate', evaluate([n]), { label: `#${n}` })));
    await until(() => holding().size === 3, 'three evaluations in flight');
    expect(pool.queued).toBe(2);
    // Shrink to 1 while all three are busy: the last two slots retire after their task.
    pool.resize(1);
    expect(pool.size).toBe(1);
    expect(pool.states().map((s) => s.retiring)).toEqual([false, true, true]);
    for (const worker of holding().values()) worker.open();
    await until(() => first.slice(0, 3).every((t) => t.done), 'the three in flight to finish');
    // The retiring workers are gone; the queued tasks run one at a time on the one left.
    await until(() => pool.states().length === 1, 'the retiring slots to go');
    expect(GatedWorker.all.filter((w) => w.terminated)).toHaveLength(2);
    let maxBusy = 0;
    const off = pool.onChange(() => (maxBusy = Math.max(maxBusy, pool.busy)));
    for (let n = 0; n < 2; n += 1) {
      await until(() => holding().size === 1, 'a queued task in flight');
      [...holding().values()][0]!.open();
      await until(() => holding().size === 0, 'it to finish');
    }
    off();
    await until(() => first.every((t) => t.done), 'all five');
    expect(first.map((t) => t.value?.evaluation.f)).toEqual([1, 2, 3, 4, 5]);
    expect(maxBusy).toBe(1);

    // Grow to 3: two new slots, whose workers start only with their first task.
    const started = GatedWorker.all.length;
    pool.resize(3);
    expect(pool.states().map((s) => [s.index, s.retiring])).toEqual([[0, false], [1, false], [2, false]]);
    expect(GatedWorker.all.length).toBe(started);
    const second = [6, 7, 8].map((n) => pool.run('evaluate', evaluate([n]), { label: `#${n}` }));
    await until(() => holding().size === 3, 'three in flight after growing');
    expect(GatedWorker.all.length).toBe(started + 2);
    // Shrink to 2 and grow back to 3 before the busy one finishes: it is kept, no worker is started.
    pool.resize(2);
    expect(pool.states().map((s) => s.retiring)).toEqual([false, false, true]);
    pool.resize(3);
    expect(pool.states().map((s) => s.retiring)).toEqual([false, false, false]);
    for (const worker of holding().values()) worker.open();
    expect((await Promise.all(second)).map((r) => r.evaluation.f)).toEqual([6, 7, 8]);
    await until(() => pool.states().length === 3 && pool.busy === 0, 'all idle');

    // Shrinking an idle pool stops the surplus worker at once.
    const stopped = GatedWorker.all.filter((w) => w.terminated).length;
    pool.resize(2);
    expect(pool.states()).toHaveLength(2);
    await tick(); // the worker is stopped once its start has resolved
    expect(GatedWorker.all.filter((w) => w.terminated)).toHaveLength(stopped + 1);
    // A retiring slot whose group is cancelled goes without a replacement; the other task goes on.
    const kept = settle(pool.run('evaluate', evaluate([10]), { label: '#10', group: 'kept' }));
    const doomed = settle(pool.run('evaluate', evaluate([9]), { label: '#9', group: 'doomed' }));
    await until(() => holding().size === 2, '#9 and #10 in flight');
    pool.resize(1);
    expect(pool.states().map((s) => [s.group, s.retiring])).toEqual([['kept', false], ['doomed', true]]);
    const before = GatedWorker.all.length;
    pool.cancelGroup('doomed');
    await tick();
    expect(doomed.error).toBeInstanceOf(CancelledError);
    expect(pool.states().map((s) => [s.group, s.retiring])).toEqual([['kept', false]]);
    expect(GatedWorker.all.length, 'no worker started for the retired slot').toBe(before);
    holding().get(10)!.open();
    await until(() => kept.done, '#10');
    expect(kept.value?.evaluation.f).toBe(10);
    pool.dispose();
  });
});
