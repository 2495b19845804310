// The worker pool (web/pool.ts) over loopback workers with the stand-in solver: one task per
// worker in flight, FIFO order, progress per slot, a crashed worker replaced while the others
// go on, a solver error reported without replacing the worker, and cancel rejecting everything.

import { describe, expect, it } from 'vitest';
import { CancelledError, WorkerPool } from '../../web/pool';
import { EMPTY_MODULE, LoopbackWorker, standIn } from './loopback';

const evaluate = (x: number[]) => ({ study: '{}', x, weights: null, derive_weights: false });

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
    pool.dispose();
    await expect(pool.run('version', {}, { label: 'late' })).rejects.toBeInstanceOf(CancelledError);
  });
});
