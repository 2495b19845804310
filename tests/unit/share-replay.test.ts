// A shared run can be resumed (web/share.ts glods_config / glods_f, web/share-replay.ts): a run
// through the real wasm GLODS, shared, decoded and replayed, gives the original GLODS state JSON
// exactly, and both ask the same next batch; a link whose f was altered (and re-packed, so its
// checksum holds) gives no state and a message; an s2 link without the fields opens as before.
// The results' local minima table reads the same state: GLODS' active points, best first.

import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { default_study } from '../../worker/pkg/railopt.js';
import type { StudyDesign } from '../../worker/protocol';
import { failedRecord, type EvaluationRecord, type StudyRecord } from '../../web/records';
import { RESULTS_LINK_PREFIX, decodeShare, encodeShare, packLink, sharedRecord, type SharedLink } from '../../web/share';
import { replaySharedState } from '../../web/share-replay';
import { StudyRun, loadGlodsApi, runConfig, type GlodsApi, type PoolLike } from '../../web/study-run';
import { MemoryStore, studyKey } from '../../web/store';
import { minifyJson } from '../../web/json-text';
import { localMinima } from '../../web/results-data';
import { LOCAL_MINIMA_CAPTION, localMinimaText } from '../../web/results-tables';
import { inflateSync } from 'fflate';

const WASM = path.join(path.resolve(import.meta.dirname, '../..'), 'worker', 'pkg', 'railopt_bg.wasm');

let glods: GlodsApi;
let study = '';
let design: StudyDesign;

beforeAll(async () => {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run "npm run build" first`);
  glods = await loadGlodsApi(await WebAssembly.compile(readFileSync(WASM)));
  study = minifyJson(default_study());
  design = glods.studyDesign(study);
});

/** A cheap objective over the study's box with full-precision values, a derailment and a failure. */
function outcome(x: number[], lower: number[], upper: number[]): number | null {
  const y = x.map((v, i) => (v - lower[i]!) / (upper[i]! - lower[i]!));
  if (y[3]! > 0.97) return Infinity;
  if (y[0]! < 0.03 && y[1]! < 0.03) return null;
  return y.reduce((s, v, i) => s + (v - 0.3 - 0.1 * i) ** 2 + 0.01 * Math.sin(7 * v + i), 0) / 3;
}

function entry(id: number, x: number[], f: number | null): EvaluationRecord {
  if (f === null) return failedRecord(x, id, 'glods', 'the worker crashed');
  return {
    id, role: 'glods', x: x.slice(), f, dp: Number.isFinite(f) ? f * 1.7 : NaN, nca: 0.65, speed: 33.3, penalty: 0,
    derailed: f === Infinity, derailment_reason: f === Infinity ? 'Nadal' : null, failed: null, cv_table: null, wall_ms: 12, steps: 100,
  };
}

/** Runs GLODS for `budget` evaluations (told in ask order, as the page tells them with one worker). */
function runRecord(budget: number, stopAfter = budget): { record: StudyRecord; state: string; config: string } {
  const pollBatch = 2 * design.variables.length;
  const config = runConfig(design, { budget, pollBatch });
  const optimizer = glods.create(config);
  const { lower, upper } = design.glods_config;
  const evaluations: EvaluationRecord[] = [];
  while (evaluations.length < stopAfter && !optimizer.is_finished()) {
    const batch = optimizer.ask();
    if (batch.points.length === 0) break;
    for (const p of batch.points) {
      if (evaluations.length >= stopAfter) break;
      const f = outcome(p.x, lower, upper);
      optimizer.tell([{ id: p.id, f }]);
      evaluations.push(entry(p.id, p.x, f));
    }
  }
  const state = optimizer.state_json();
  optimizer.free();
  const reference: EvaluationRecord = { ...entry(0, design.original_x, 1), id: null, role: 'reference' };
  const record: StudyRecord = {
    key: 'k', name: 'study', study, design, weights: '{"stand-in":1}', glods_state: state, evaluations: [reference, ...evaluations],
    status: evaluations.length >= budget ? 'finished' : 'paused', finish_message: null, workers: 2,
    created: 1, updated: 2, budget, poll_batch: pollBatch, elapsed_ms: 5, glods_config: config,
  };
  return { record, state, config };
}

function decoded(fragment: string): SharedLink {
  const result = decodeShare(fragment);
  if (!result.ok) throw new Error(result.error.message);
  return result.link;
}

/** A pool that evaluates a GLODS point with `outcome` at once (rejects a failure, derails +∞). */
function evaluatingPool(): PoolLike {
  const { lower, upper } = design.glods_config;
  return {
    size: 2,
    busy: 0,
    busyIn: () => 0,
    cancelGroup: () => {},
    states: () => [],
    onChange: () => () => {},
    run: ((_method: string, params: { x: number[] | null }) => {
      const f = outcome(params.x!, lower, upper);
      if (f === null) return Promise.reject(new Error('the worker crashed'));
      const evaluation = {
        x: params.x!, f: f === Infinity ? 'inf' : f, dp: 0, nca: 0.65, speed: 33.3, penalty: 0, derailed: f === Infinity,
        derailment_reason: f === Infinity ? 'Nadal' : null, cv_table: null, cost: { steps: 1 },
      };
      return Promise.resolve({ evaluation, wall_ms: 1 });
    }) as unknown as PoolLike['run'],
  };
}

describe('a shared run carries its GLODS state', () => {
  it('a 40-evaluation run replays to the same state and the same next batch', () => {
    // Paused with 37 of 40 told, mid-batch: the replay must leave the same pending points.
    const { record, state } = runRecord(40, 37);
    const encoding = encodeShare(study, record);
    // A record of an older page (no stored configuration) gives the same link: the study's
    // configuration with the run's budget and poll batch.
    expect(encodeShare(study, { ...record, glods_config: undefined }).fragment).toBe(encoding.fragment);
    expect(encoding.dropped).toBe(false);
    expect(encoding.evaluations).toBe(38);
    const link = decoded(encoding.fragment);
    expect(link.glodsF).toHaveLength(37);
    expect(link.glodsF!.some((f) => f === Infinity)).toBe(true);
    expect(link.glodsF!.some((f) => Number.isNaN(f))).toBe(true);
    const replay = replaySharedState(glods, link);
    expect(replay.message).toBeNull();
    expect(replay.state).toBe(state);
    const shared = sharedRecord(link, design, 3, replay.state);
    expect(shared.glods_state).toBe(state);
    expect(shared.poll_batch).toBe(record.poll_batch);
    const a = glods.restore(state);
    const b = glods.restore(shared.glods_state!);
    const next = a.ask();
    expect(next.points.length).toBeGreaterThan(0);
    expect(b.ask()).toEqual(next);
    a.free();
    b.free();
  });

  it('the study run adopts the replayed run when the browser holds none, and resumes it', async () => {
    const { record, state } = runRecord(40, 37);
    const link = decoded(encodeShare(study, record).fragment);
    const shared = sharedRecord(link, design, 3, replaySharedState(glods, link).state);
    const store = new MemoryStore();
    const run = new StudyRun({ glods, store, pool: () => evaluatingPool() });
    expect(await run.adopt({ ...shared, status: 'running' })).toBe(true);
    expect(run.phase).toBe('paused');
    const stored = await store.get(studyKey(study));
    expect(stored?.glods_state).toBe(state);
    expect(stored?.status).toBe('paused');
    expect(run.current?.evaluations).toHaveLength(38);
    // A second link of the same study does not replace the stored run.
    expect(await new StudyRun({ glods, store, pool: () => ({ size: 1 }) as unknown as PoolLike }).adopt(shared)).toBe(false);
    // Resume: the 3 untold points of the pending batch are evaluated, and the run ends as the unshared one.
    run.resume(2);
    await run.settled();
    expect(run.current?.status).toBe('finished');
    expect(run.current?.evaluations.filter((e) => e.role === 'glods')).toHaveLength(40);
    expect(run.current?.glods_state).toBe(runRecord(40).state);
  });

  it('a run whose budget was raised after it finished replays to the same state', () => {
    const { lower, upper } = design.glods_config;
    const { record } = runRecord(20);
    const optimizer = glods.restore(record.glods_state!);
    optimizer.set_budget(30);
    while (!optimizer.is_finished()) {
      const batch = optimizer.ask();
      if (batch.points.length === 0) break;
      for (const p of batch.points) {
        const f = outcome(p.x, lower, upper);
        optimizer.tell([{ id: p.id, f }]);
        record.evaluations.push(entry(p.id, p.x, f));
      }
    }
    record.glods_state = optimizer.state_json();
    record.budget = 30;
    record.budget_changes = [[20, 30]];
    optimizer.free();
    const link = decoded(encodeShare(study, record).fragment);
    expect(link.glodsBudgets).toEqual([[20, 30]]);
    const replay = replaySharedState(glods, link);
    expect(replay.message).toBeNull();
    expect(replay.state).toBe(record.glods_state);
    expect(sharedRecord(link, design, 3, replay.state).budget_changes).toEqual([[20, 30]]);
    // Without the change the replay does not reach the state: it says so rather than give another.
    delete link.glodsBudgets;
    expect(replaySharedState(glods, link).state).toBeNull();
  });

  it('a budget raised mid-batch on a resume replays to the same state', () => {
    const { lower, upper } = design.glods_config;
    const { record } = runRecord(20, 13);
    const optimizer = glods.restore(record.glods_state!);
    optimizer.set_budget(26);
    record.budget_changes = [[13, 26]];
    while (!optimizer.is_finished()) {
      const batch = optimizer.ask();
      if (batch.points.length === 0) break;
      for (const p of batch.points) {
        const f = outcome(p.x, lower, upper);
        optimizer.tell([{ id: p.id, f }]);
        record.evaluations.push(entry(p.id, p.x, f));
      }
    }
    record.glods_state = optimizer.state_json();
    record.budget = 26;
    optimizer.free();
    expect(record.evaluations.filter((e) => e.role === 'glods')).toHaveLength(26);
    const replay = replaySharedState(glods, decoded(encodeShare(study, record).fragment));
    expect(replay).toEqual({ state: record.glods_state, message: null });
  });

  it('a link too long for its evaluations carries the study alone, and so no state', () => {
    const { record } = runRecord(40);
    const encoding = encodeShare(study, record, 2_000);
    expect(encoding.dropped).toBe(true);
    const link = decoded(encoding.fragment);
    expect(link.evaluations).toBeUndefined();
    expect(link.glodsConfig).toBeUndefined();
    expect(replaySharedState(glods, link)).toEqual({ state: null, message: null });
  });

  it('a finished run replays to its finished state', () => {
    const { record, state } = runRecord(40);
    const link = decoded(encodeShare(study, record).fragment);
    const replay = replaySharedState(glods, link);
    expect(replay).toEqual({ state, message: null });
  });

  it('a link with an altered f gives no state and says why; its evaluations still open', () => {
    const { record } = runRecord(40);
    const fragment = encodeShare(study, record).fragment;
    const payload = JSON.parse(new TextDecoder().decode(inflate(fragment))) as { glods_f: unknown[] };
    const i = payload.glods_f.findIndex((f) => typeof f === 'number' && f > 0.1);
    payload.glods_f[i] = (payload.glods_f[i] as number) * 1.5;
    const link = decoded(packLink(2, JSON.stringify(payload)));
    expect(link.evaluations).toHaveLength(41);
    const replay = replaySharedState(glods, link);
    expect(replay.state).toBeNull();
    expect(replay.message).toMatch(/GLODS state cannot be rebuilt.*does not match.*damaged or was made by another railopt version/);
    expect(sharedRecord(link, design, 3, replay.state).glods_state).toBeNull();
  });

  it('an altered last digit of an f still cannot pass unnoticed by the next ask', () => {
    const { record } = runRecord(40, 30);
    const payload = JSON.parse(new TextDecoder().decode(inflate(encodeShare(study, record).fragment))) as { glods_f: unknown[] };
    // The first value: every later ask depends on it.
    payload.glods_f[0] = (payload.glods_f[0] as number) * (1 + 1e-12);
    const replay = replaySharedState(glods, decoded(packLink(2, JSON.stringify(payload))));
    // Either a later point differs (no state), or GLODS asked the same points: then the state differs only in that value.
    if (replay.state !== null) expect(replay.state).not.toBe(record.glods_state);
    else expect(replay.message).toMatch(/cannot be rebuilt/);
  });

  it('an s2 link without the GLODS fields opens as before, without a state or a message', () => {
    const { record } = runRecord(40, 12);
    const payload = JSON.parse(new TextDecoder().decode(inflate(encodeShare(study, record).fragment))) as Record<string, unknown>;
    delete payload.glods_config;
    delete payload.glods_f;
    const link = decoded(packLink(2, JSON.stringify(payload)));
    expect(link.evaluations).toHaveLength(13);
    expect(link.glodsConfig).toBeUndefined();
    expect(replaySharedState(glods, link)).toEqual({ state: null, message: null });
    expect(sharedRecord(link, design, 3).glods_state).toBeNull();
  });

  it('damaged GLODS fields leave the link readable, with a message', () => {
    const { record } = runRecord(40, 12);
    const payload = JSON.parse(new TextDecoder().decode(inflate(encodeShare(study, record).fragment))) as Record<string, unknown>;
    payload.glods_f = (payload.glods_f as unknown[]).slice(1);
    const link = decoded(packLink(2, JSON.stringify(payload)));
    expect(link.evaluations).toHaveLength(13);
    const replay = replaySharedState(glods, link);
    expect(replay.state).toBeNull();
    expect(replay.message).toMatch(/11 GLODS values for 12 GLODS evaluations/);
  });

  it('measures the link size cost of the GLODS fields', () => {
    const cost = (n: number) => {
      const { record } = runRecord(n);
      const fragment = encodeShare(study, record).fragment;
      const payload = JSON.parse(new TextDecoder().decode(inflate(fragment))) as Record<string, unknown>;
      const values = payload.glods_f;
      delete payload.glods_f;
      const configOnly = packLink(2, JSON.stringify(payload)).length;
      delete payload.glods_config;
      const without = packLink(2, JSON.stringify(payload)).length;
      payload.glods_f = values;
      return { total: fragment.length, without, config: configOnly - without, values: fragment.length - configOnly };
    };
    const small = cost(40);
    const large = cost(100);
    const perEvaluation = large.values / 100;
    console.log(
      `GLODS fields, 40 evaluations: link ${small.without} → ${small.total} characters (config ${small.config}, values ${small.values}); ` +
        `100 evaluations: ${large.without} → ${large.total} (config ${large.config}, values ${large.values}: ${perEvaluation.toFixed(1)} per evaluation)`,
    );
    expect(perEvaluation).toBeLessThan(30);
    expect(large.config).toBeLessThan(400);
  });
});

describe('the local minima of a run', () => {
  it('are the active points of its GLODS state, best first, with step, converged and basin', () => {
    const { record } = runRecord(40);
    const minima = localMinima(record, glods)!;
    expect(minima.length).toBeGreaterThan(0);
    const restored = glods.restore(record.glods_state!);
    expect(minima.length).toBe(restored.active_points().length);
    restored.free();
    for (let k = 1; k < minima.length; k += 1) expect(minima[k]!.f).toBeGreaterThanOrEqual(minima[k - 1]!.f);
    expect(minima.reduce((n, m) => n + m.basin_evaluations, 0)).toBeGreaterThan(0);
    const { head, rows } = localMinimaText(minima, design);
    expect(LOCAL_MINIMA_CAPTION).toBe('Local minima found (GLODS active points)');
    expect(head).toEqual(['', 'f', ...design.variables.map((v) => v.label), 'step', 'converged', 'basin (evaluations)']);
    expect(rows).toHaveLength(minima.length);
    expect(rows[0]![0]).toBe('1');
    expect(rows[0]!.at(-2)).toMatch(/^(yes|no)$/);
    expect(rows[0]!.at(-1)).toBe(String(minima[0]!.basin_evaluations));
    expect(rows[0]![2]).toMatch(/× 10⁶ N\/m$/);
    // No state (a link without the GLODS fields): no table.
    expect(localMinima({ ...record, glods_state: null }, glods)).toBeNull();
    expect(localMinima(record, null)).toBeNull();
  });
});

/** The payload bytes of an s2 fragment (base64url → deflate-raw, CRC stripped). */
function inflate(fragment: string): Uint8Array {
  expect(fragment.startsWith(RESULTS_LINK_PREFIX)).toBe(true);
  const text = fragment.slice(RESULTS_LINK_PREFIX.length);
  const bytes = Uint8Array.from(Buffer.from(text.replace(/-/g, '+').replace(/_/g, '/'), 'base64'));
  return inflateSync(bytes.subarray(0, bytes.length - 4));
}
