// Opening a study link in a worker of its own (web/link-open.ts, worker/open-link.ts): a worker
// that does not answer is terminated after the time limit and the link is refused with that
// reason; a worker that fails is a refusal too; on the real solver, a link needing a measured
// file, one with 20 000 bodies and one with too many track zones are refused naming the field,
// and a good link comes back with its design.

import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { Dispatcher } from '../../worker/dispatch';
import { loadSolver } from '../../worker/load';
import type { SolverApi } from '../../worker/dispatch';
import { openLink } from '../../worker/open-link';
import { openLinkInWorker } from '../../web/link-open';
import { MAX_LINK_EVALUATIONS, encodeShare, encodeStudy } from '../../web/share';
import type { StudyRecord } from '../../web/records';
import type { WorkerPort } from '../../web/solver';
import { EMPTY_MODULE, LoopbackWorker } from './loopback';

const WASM = path.resolve(import.meta.dirname, '../..', 'worker', 'pkg', 'railopt_bg.wasm');

/** A worker that takes every message and never answers, counting terminations. */
class SilentWorker implements WorkerPort {
  terminated = 0;
  postMessage(): void {}
  addEventListener(): void {}
  terminate(): void {
    this.terminated += 1;
  }
}

let solver: SolverApi;
let study: { vehicle: { bodies: { name: string; role: string }[] }; track: { irregularities: unknown; sections: unknown[]; repeats: number } };

beforeAll(async () => {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run "npm run build" first`);
  solver = await loadSolver(await WebAssembly.compile(readFileSync(WASM)));
  study = JSON.parse(solver.default_study());
});

describe('a link opened in its own worker', () => {
  it('a worker that does not answer is terminated at the time limit and the link refused', async () => {
    const worker = new SilentWorker();
    const started = performance.now();
    const opened = await openLinkInWorker('#s1.AAAA', () => worker, EMPTY_MODULE, 200);
    const ms = performance.now() - started;
    expect(opened).toEqual({ ok: false, message: 'opening it took longer than 0.2 s, so it was stopped', errors: [] });
    expect(worker.terminated).toBe(1);
    expect(ms).toBeGreaterThanOrEqual(190);
    expect(ms).toBeLessThan(1000);
  });

  it('a worker that fails to load refuses the link with the reason, and is terminated', async () => {
    const worker = new LoopbackWorker(async () => {
      throw new Error('no wasm here');
    });
    let terminated = 0;
    worker.terminate = () => void (terminated += 1);
    const opened = await openLinkInWorker('#s1.AAAA', () => worker, EMPTY_MODULE, 2000);
    expect(opened).toMatchObject({ ok: false, message: 'it could not be read (no wasm here)' });
    expect(terminated).toBe(1);
  });

  it('the real solver behind the worker: a good link comes back with its design', async () => {
    const opened = await openLinkInWorker(encodeStudy(JSON.stringify(study)), () => new LoopbackWorker(solver), EMPTY_MODULE, 5000);
    expect(opened.ok).toBe(true);
    if (opened.ok) {
      expect(opened.design.variables.length).toBeGreaterThan(0);
      expect(opened.evaluationsProblem).toBeNull();
    }
  });

  it('a study with measured irregularities is refused: only the CLI reads the file', () => {
    const measured = structuredClone(study);
    measured.track.irregularities = { kind: 'measured', file: 'track.csv', blend_length: 10 };
    const opened = openLink(solver, encodeStudy(JSON.stringify(measured)));
    expect(opened).toMatchObject({
      ok: false,
      message: expect.stringContaining('this study needs a measured irregularity file, which only the CLI can read'),
      errors: [{ path: 'track.irregularities.kind' }],
    });
  });

  it('a study with 20 000 bodies is refused at once, naming vehicle.bodies and the limit', () => {
    const big = structuredClone(study);
    const frame = big.vehicle.bodies.find((b) => b.role === 'bogie_frame')!;
    for (let i = 0; i < 20_000; i += 1) big.vehicle.bodies.push({ ...frame, name: `extra_${i}` });
    const fragment = encodeStudy(JSON.stringify(big));
    const started = performance.now();
    const opened = openLink(solver, fragment);
    // Decoding 2.3 MB of JSON and counting: ~0.3 s here; the page's limit for a link is 5 s.
    expect(performance.now() - started, 'ms').toBeLessThan(2000);
    expect(opened).toMatchObject({
      ok: false,
      errors: [{ path: 'vehicle.bodies', message: '20007 bodies: this page shows studies of at most 64 bodies' }],
    });
  });

  it('a track of more zones than the page draws is refused, naming track.repeats', () => {
    const long = structuredClone(study);
    long.track.sections = Array.from({ length: 200 }, () => ({ kind: 'tangent', length: 10 }));
    long.track.repeats = 1000;
    const opened = openLink(solver, encodeStudy(JSON.stringify(long)));
    expect(opened).toMatchObject({ ok: false, errors: [{ path: 'track.repeats' }] });
  });

  it('check_study, the check of files and the editor: page limits first, then the solver', async () => {
    const dispatcher = new Dispatcher(async () => solver);
    await dispatcher.handle({ id: 1, method: 'init', params: { module: EMPTY_MODULE } });
    const check = async (text: string) => dispatcher.handle({ id: 2, method: 'check_study', params: { study: text } });
    expect(await check(JSON.stringify(study))).toEqual({ id: 2, ok: true, result: [] });
    const measured = structuredClone(study);
    measured.track.irregularities = { kind: 'measured', file: 'track.csv', blend_length: 10 };
    expect(await check(JSON.stringify(measured))).toMatchObject({ ok: true, result: [{ path: 'track.irregularities.kind' }] });
    const invalid = structuredClone(study) as unknown as { vehicle: { bodies: { mass: number }[] } };
    invalid.vehicle.bodies[0]!.mass = -1;
    expect(await check(JSON.stringify(invalid))).toMatchObject({ ok: true, result: [{ path: 'vehicle.bodies[0].mass' }] });
  });

  it('a link with more evaluations than the page takes keeps the study and leaves them out, saying why', () => {
    const text = JSON.stringify(study);
    const design = solver.study_design(text);
    const evaluations = Array.from({ length: MAX_LINK_EVALUATIONS + 1 }, (_, id) => ({
      id, role: 'glods' as const, x: design.original_x.slice(), f: id, dp: 1, nca: 1, speed: 40, penalty: 0, derailed: false,
      derailment_reason: null, failed: null, cv_table: null, wall_ms: 1, steps: 1,
    }));
    const record: StudyRecord = {
      key: 'k', name: 'n', study: text, design, weights: null, glods_state: null, evaluations, status: 'finished',
      finish_message: null, workers: 1, created: 0, updated: 0,
    };
    const opened = openLink(solver, encodeShare(text, record, 1_000_000).fragment);
    expect(opened.ok).toBe(true);
    if (opened.ok) {
      expect(opened.link.evaluations).toBeUndefined();
      expect(opened.evaluationsProblem).toBe(`the link holds ${MAX_LINK_EVALUATIONS + 1} evaluations, this page takes at most ${MAX_LINK_EVALUATIONS} from a link`);
    }
    record.evaluations = evaluations.slice(0, MAX_LINK_EVALUATIONS);
    const fits = openLink(solver, encodeShare(text, record, 1_000_000).fragment);
    expect(fits).toMatchObject({ ok: true, evaluationsProblem: null });
    if (fits.ok) expect(fits.link.evaluations).toHaveLength(MAX_LINK_EVALUATIONS);
  });
});
