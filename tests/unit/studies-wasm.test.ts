// The preliminary studies' plans and aggregations (crate/src/wasm/studies.rs) on the real railopt
// wasm in Node, through the worker protocol (worker/dispatch.ts) as the page's workers answer
// them: the plans' cases (paper §4.1 T1–T6; §4.2 one run of N sections; §4.4 Table 6's 13
// variables × 5 values with the shared all-at-0.5 point), the aggregations of hand-made CaseCvs
// whose results are known, and one real case run with `run_case_cv` and aggregated.

import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { Dispatcher } from '../../worker/dispatch';
import { loadSolver } from '../../worker/load';
import type { CaseCv, CaseRunInput, CvTable, Method, Params, Result, RunCost } from '../../worker/protocol';

const ROOT = path.resolve(import.meta.dirname, '../..');
const WASM = path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm');

let dispatcher: Dispatcher;
let nextId = 1;
let study = '';

interface StudyQuantity {
  name: string;
  channel: string;
  k: number;
  limit_tangent: number;
  limit_curve: number;
  group: 'safety' | 'ride';
}

async function call<M extends Method>(method: M, params: Params<M>): Promise<Result<M>> {
  const reply = await dispatcher.handle({ id: nextId++, method, params });
  if (!reply.ok) throw new Error(`${method}: ${reply.error.message}`);
  return reply.result as Result<M>;
}

const NO_COST: RunCost = { steps: 0, rhs_evaluations: 0, simulated_time_s: 0, wall_time_s: null };

/**
 * A completed CaseCv whose every CV is `fraction` of its limit; `sections` per-section values per
 * zone, all equal to the CV (so the CV over the first n sections is the same for every n).
 */
function tableAt(fraction: number, sections = 0): CaseCv {
  const quantities = (JSON.parse(study) as { homologation: { quantities: StudyQuantity[] } }).homologation.quantities;
  const cell = (limit: number) => ({
    value: fraction * limit,
    limit,
    ratio: fraction,
    pass: fraction <= 1,
    section_values: Array.from({ length: sections }, () => fraction * limit),
  });
  const table: CvTable = {
    rows: quantities.map((q, index) => ({
      i: index + 1,
      quantity: {
        name: q.name,
        channel: q.channel,
        filter: { kind: 'low_pass', cutoff_hz: 10 },
        filter_poles: 4,
        statistic: { kind: 'rms' },
        k: q.k,
        limit_tangent: q.limit_tangent,
        limit_curve: q.limit_curve,
        group: q.group,
      },
      tangent: cell(q.limit_tangent),
      curve: cell(q.limit_curve),
    })),
    sections: [],
  };
  return { kind: 'completed', table };
}

beforeAll(async () => {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run "npm run build" first`);
  const module = await WebAssembly.compile(readFileSync(WASM));
  dispatcher = new Dispatcher(loadSolver);
  await call('init', { module });
  const document = JSON.parse(await call('default_study', {})) as { track: { repeats: number } };
  document.track.repeats = 1;
  study = JSON.stringify(document);
});

describe('the preliminary studies split into plans and aggregations (real wasm)', () => {
  it('plans the screening as T1–T6 at NCA 0.5 on the study repeats, or the scenarios asked', async () => {
    const plan = await call('screening_plan', { study, scenarios: null });
    expect(plan.map((c) => c.name)).toEqual(['T1', 'T2', 'T3', 'T4', 'T5', 'T6']);
    for (const c of plan) {
      const document = JSON.parse(c.study) as { run: { nca: number }; track: { repeats: number } };
      // §4.1: every scenario at NCA = 0.5 m/s².
      expect(document.run.nca, c.name).toBe(0.5);
      expect(document.track.repeats, c.name).toBe(1);
      expect(await call('validate_study', { study: c.study }), c.name).toEqual([]);
      expect(c.simulated_s, c.name).toBeCloseTo(c.length_m / c.speed_mps, 12);
      expect(c.speed_mps).toBeGreaterThan(0);
    }
    const two = await call('screening_plan', { study, scenarios: ['t1', 'T4'] });
    expect(two.map((c) => c.name)).toEqual(['T1', 'T4']);
    await expect(call('screening_plan', { study, scenarios: ['T9'] })).rejects.toThrow(/T9/);
  });

  it('plans the sensitivity as 13 × 5 points with the shared all-at-0.5 point once (53 runs)', async () => {
    const plan = await call('sensitivity_plan', { study, chi: 0.1, values: null, variables: null });
    // §4.4: 13 variables × {0.40, 0.45, 0.50, 0.55, 0.60}; x = 0.5 for all is one design, run once.
    expect(plan).toHaveLength(13 * 4 + 1);
    expect(new Set(plan.map((c) => c.name)).size).toBe(plan.length);
    const two = await call('sensitivity_plan', { study, chi: 0.1, values: [0.4, 0.6], variables: [13] });
    expect(two).toHaveLength(2);
    await expect(call('sensitivity_plan', { study, chi: 1.5, values: null, variables: null })).rejects.toThrow(/chi = 1.5/);
  });

  it('plans the track length as one run of N sections', async () => {
    const plan = await call('track_length_plan', { study, sections: 4, band: 0.05 });
    expect(plan).toHaveLength(1);
    const document = JSON.parse(plan[0]!.study) as { track: { repeats: number } };
    expect(document.track.repeats).toBe(4);
  });

  it('refuses bad arguments with their name', async () => {
    await expect(call('track_length_plan', { study, sections: 2.5, band: 0.05 })).rejects.toThrow(/params\.sections: must be a whole number/);
    await expect(call('track_length_plan', { study, sections: 3, band: 0 })).rejects.toThrow(/params\.band/);
    await expect(
      call('screening_result', { study, scenarios: null, cases: 'x' as unknown as CaseRunInput[], workers: 1 }),
    ).rejects.toThrow(/params\.cases/);
    await expect(
      call('screening_result', { study, scenarios: ['T1'], cases: [{ name: 'T1', case_cv: { kind: 'bogus' } as unknown as CaseCv, cost: NO_COST }], workers: 1 }),
    ).rejects.toThrow(/cases: .*bogus/);
    await expect(call('sensitivity_plan', { study, chi: 0.1, values: null, variables: [14] })).rejects.toThrow(/k = 14/);
  });

  it('aggregates hand-made CaseCvs of the screening: 40 % bars, a derailed scenario without bars', async () => {
    const derailed: CaseCv = { kind: 'derailed', derailment: { reason: 'flange climb', distance_m: 120, time_s: 3.5 } };
    // Any order: the aggregation matches the cases to the plan by name.
    const cases: CaseRunInput[] = [
      { name: 'T4', case_cv: derailed, cost: NO_COST },
      { name: 'T1', case_cv: tableAt(0.4), cost: NO_COST },
    ];
    const result = await call('screening_result', { study, scenarios: ['T1', 'T4'], cases, workers: 2 });
    expect(result.scenarios.map((s) => s.name)).toEqual(['T1', 'T4']);
    const t1 = result.scenarios[0]!;
    expect(t1.percent).toHaveLength(16);
    for (const p of t1.percent) {
      expect(p.tangent_percent, `i = ${p.i}`).toBeCloseTo(40, 10);
      expect(p.curve_percent, `i = ${p.i}`).toBeCloseTo(40, 10);
    }
    expect(result.scenarios[1]!.percent).toEqual([]);
    expect(result.scenarios[1]!.cv).toEqual(derailed);
    expect(result.workers).toBe(2);
    await expect(
      call('screening_result', { study, scenarios: ['T1', 'T4'], cases: cases.slice(1), workers: 1 }),
    ).rejects.toThrow(/no result for case "T4"/);
    await expect(
      call('screening_result', { study, scenarios: ['T1'], cases, workers: 1 }),
    ).rejects.toThrow(/"T4" is not a case of this plan/);
  });

  it('aggregates a hand-made track-length run: equal section values settle after one section', async () => {
    const sections = 3;
    const plan = await call('track_length_plan', { study, sections, band: 0.05 });
    const result = await call('track_length_result', {
      study,
      sections,
      band: 0.05,
      cases: [{ name: plan[0]!.name, case_cv: tableAt(0.5, sections), cost: NO_COST }],
    });
    expect(result.series).toHaveLength(32);
    expect(result.length_m).toEqual([1, 2, 3].map((n) => n * result.section_length_m));
    for (const s of result.series) {
      // mean + K·std of equal values is the value itself, for every n.
      for (const v of s.values) expect(v as number, `${s.name} j=${s.j}`).toBeCloseTo(0.5 * s.limit, 12);
      expect(s.settling_sections).toBe(1);
      expect(s.settled).toBe(true);
    }
    expect(result.safety_settling_length_m).toBeCloseTo(result.section_length_m, 9);
  });

  it('aggregates hand-made sensitivity runs: only the NCA runs at x ≠ 0.5 differ, so NCA ranks first', async () => {
    const values = [0.4, 0.5, 0.6];
    const plan = await call('sensitivity_plan', { study, chi: 0.1, values, variables: [2, 13] });
    // Variable 2 at 0.4, 0.5, 0.6, then NCA at 0.4 and 0.6 (its 0.5 is the shared point).
    expect(plan).toHaveLength(5);
    const cases = plan.map((c, index) => ({
      name: c.name,
      case_cv: tableAt(index >= 3 ? 0.7 : 0.5),
      cost: NO_COST,
    }));
    const result = await call('sensitivity_result', { study, chi: 0.1, values, variables: [2, 13], cases, workers: 3 });
    expect(result.variables.map((v) => v.k)).toEqual([2, 13]);
    expect(result.variables[0]!.delta_dp).toBe(0);
    expect(result.variables[1]!.delta_dp as number).toBeGreaterThan(0);
    expect(result.ranking[0]).toBe(result.variables[1]!.label);
    expect(result.variables[1]!.rank).toBe(1);
  });

  it('runs one real screening case in the worker and aggregates it to CV/limit in %', async () => {
    const plan = await call('screening_plan', { study, scenarios: ['T1'] });
    const progress: number[] = [];
    const reply = await dispatcher.handle(
      { id: nextId++, method: 'run_case_cv', params: { name: 'T1', study: plan[0]!.study } },
      (_id, p) => progress.push(p),
    );
    if (!reply.ok) throw new Error(reply.error.message);
    const run = reply.result as Result<'run_case_cv'>;
    expect(progress.at(-1)).toBe(1);
    expect(run.cost.steps).toBeGreaterThan(0);
    expect(run.case_cv.kind).toBe('completed');
    const result = await call('screening_result', {
      study,
      scenarios: ['T1'],
      cases: [{ name: run.name, case_cv: run.case_cv, cost: run.cost }],
      workers: 1,
    });
    const table = (run.case_cv as { table: CvTable }).table;
    result.scenarios[0]!.percent.forEach((p, index) => {
      expect(p.tangent_percent).toBe(100 * table.rows[index]!.tangent.ratio);
      expect(p.curve_percent).toBe(100 * table.rows[index]!.curve.ratio);
    });
  });
});
