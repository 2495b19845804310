// A hand-made StudyRecord for the results views' tests (unit and end-to-end): the paper's four
// design variables (Table 7), the reference run of the original design and six GLODS
// evaluations — the centre of the domain, the paper's optimum (Table 8), an infeasible point,
// a derailed run, a failed evaluation and one more feasible point. CV tables have the 16 rows of
// Table 3 / Table 5 (CONTRACTS.md limits); their values are Table 5's published CVs of the
// original design, scaled per evaluation, so the ratios span green, amber and red. The weights
// are Table 5's w_ij. The f, DP, NCA and speed of the Initial, Optimal and Original columns are
// Table 8's (f = 0.446, 0.237, 104.202; V = 36.88, 38.54, 29.30 m/s).

import type { CvRow, CvTable } from '../../worker/protocol';
import type { EvaluationRecord, StudyRecord } from '../../web/records';

/** Table 3 / Table 5: name, group, limit tangent, limit curve. */
export const QUANTITIES: [string, 'safety' | 'ride', number, number][] = [
  ['ÿ+s W1', 'safety', 11.4, 11.4],
  ['ÿ+s W4', 'safety', 11.4, 11.4],
  ['ÿ*s F', 'safety', 3.0, 2.6],
  ['ÿ*s R', 'safety', 3.0, 2.6],
  ['z̈*s F', 'safety', 5.0, 5.0],
  ['z̈*s R', 'safety', 5.0, 5.0],
  ['ÿ*q F', 'ride', 2.5, 2.5],
  ['ÿ*q R', 'ride', 2.5, 2.5],
  ['z̈*q F', 'ride', 2.5, 2.5],
  ['z̈*q R', 'ride', 2.5, 2.5],
  ['ÿ*rms F', 'ride', 0.5, 0.5],
  ['ÿ*rms R', 'ride', 0.5, 0.5],
  ['z̈*rms F', 'ride', 1.0, 1.0],
  ['z̈*rms R', 'ride', 1.0, 1.0],
  ['ÿ*qst F', 'ride', 1.5, 1.5],
  ['ÿ*qst R', 'ride', 1.5, 1.5],
];

/** Table 5: CV_i1, CV_i2 of the original design. */
export const TABLE5_CV: [number, number][] = [
  [0.797, 2.132], [0.604, 1.965], [0.762, 2.05], [0.836, 2.171], [0.037, 0.053], [0.045, 0.056],
  [0.531, 0.402], [0.504, 0.411], [0.028, 0.041], [0.034, 0.043], [0.357, 0.275], [0.357, 0.279],
  [0.022, 0.03], [0.027, 0.032], [0.193, 1.329], [0.186, 1.358],
];

/** Table 5: w_i1, w_i2. */
export const TABLE5_WEIGHTS: [number, number][] = [
  [0.104, 0.093], [0.079, 0.086], [0.378, 0.393], [0.415, 0.417], [0.011, 0.005], [0.013, 0.006],
  [0.098, 0.048], [0.093, 0.049], [0.005, 0.005], [0.006, 0.005], [0.329, 0.166], [0.329, 0.168],
  [0.01, 0.009], [0.013, 0.01], [0.059, 0.267], [0.057, 0.273],
];

/** A CV table whose values are Table 5's times `scale` (and row `i` times `rowScale[i]` when given). */
export function cvTable(scale: number, rowScale: Record<number, number> = {}): CvTable {
  const rows: CvRow[] = QUANTITIES.map(([name, group, limitTangent, limitCurve], k) => {
    const factor = scale * (rowScale[k + 1] ?? 1);
    const [tangent, curve] = TABLE5_CV[k]!;
    const cell = (value: number, limit: number) => ({ value, limit, ratio: value / limit, pass: value <= limit, section_values: [value] });
    return {
      i: k + 1,
      quantity: { name, group, limit_tangent: limitTangent, limit_curve: limitCurve },
      tangent: cell(tangent * factor, limitTangent),
      curve: cell(curve * factor, limitCurve),
    };
  });
  return { rows, sections: [{ zone: 'tangent', start_m: 50, end_m: 250 }, { zone: 'curve', start_m: 75, end_m: 175 }] };
}

function evaluation(partial: Partial<EvaluationRecord> & Pick<EvaluationRecord, 'id' | 'role' | 'x'>): EvaluationRecord {
  return {
    f: NaN, dp: NaN, nca: partial.x[3] ?? NaN, speed: NaN, penalty: 0, derailed: false, derailment_reason: null, failed: null,
    cv_table: null, wall_ms: 4200, steps: 12000,
    ...partial,
  };
}

/** Index in `fixtureRecord().evaluations` of each named evaluation. */
export const FIXTURE = { reference: 0, initial: 1, optimal: 2, infeasible: 3, derailed: 4, failed: 5, good: 6 } as const;

/** The fixture: 7 evaluation records (the reference run and GLODS ids 0..5). */
export function fixtureRecord(): StudyRecord {
  const evaluations: EvaluationRecord[] = [
    // Table 8 "Original": NCA 0, V = 29.30 m/s, f = 104.202 (penalty-dominated: row 4 curve over its limit).
    evaluation({ id: null, role: 'reference', x: [1e6, 1e6, 1e6, 0], f: 104.202, dp: 1.0, speed: 29.3, penalty: 88.1, cv_table: cvTable(1, { 4: 1.25 }) }),
    // Table 8 "Initial": the centre of the domain.
    evaluation({ id: 0, role: 'glods', x: [1e6, 1e6, 1e6, 0.5], f: 0.446, dp: 1.392, speed: 36.88, cv_table: cvTable(0.9) }),
    // Table 8 "Optimal".
    evaluation({ id: 1, role: 'glods', x: [1.893e6, 0.325e6, 1.163e6, 0.625], f: 0.237, dp: 1.099, speed: 38.54, cv_table: cvTable(0.8, { 4: 1.2 }) }),
    evaluation({ id: 2, role: 'glods', x: [0.55e6, 1.45e6, 1e6, 0.75], f: 12.5, dp: 1.6, speed: 40.1, penalty: 10.2, cv_table: cvTable(1.3) }),
    evaluation({
      id: 3, role: 'glods', x: [0.1e6, 0.1e6, 1.9e6, 1], f: Infinity, dp: Infinity, speed: 41.5, penalty: NaN, derailed: true,
      derailment_reason: 'flange climbing, wheelset 1 left, s = 212.4 m',
    }),
    evaluation({ id: 4, role: 'glods', x: [1.9e6, 1.9e6, 0.1e6, 0], failed: 'the solver crashed: RuntimeError: unreachable', wall_ms: 0, steps: 0 }),
    evaluation({ id: 5, role: 'glods', x: [1.45e6, 0.55e6, 1e6, 0.25], f: 0.31, dp: 1.12, speed: 33.2, cv_table: cvTable(0.7) }),
  ];
  return {
    key: 'fixture-0001',
    name: 'Results fixture (paper Table 5 / Table 8)',
    study: '{"schema":1,"name":"Results fixture (paper Table 5 / Table 8)"}',
    design: {
      variables: [
        { label: 'k_PS,long', unit: 'N/m', lower: 0.1e6, upper: 1.9e6, original: 1e6 },
        { label: 'k_PS,lat', unit: 'N/m', lower: 0.1e6, upper: 1.9e6, original: 1e6 },
        { label: 'k_SS,lat', unit: 'N/m', lower: 0.1e6, upper: 1.9e6, original: 1e6 },
        { label: 'NCA', unit: 'm/s²', lower: 0, upper: 1, original: 0 },
      ],
      original_x: [1e6, 1e6, 1e6, 0],
      nca_index: 3,
      glods_config: { lower: [0.1e6, 0.1e6, 0.1e6, 0], upper: [1.9e6, 1.9e6, 1.9e6, 1], budget: 431, seed: 1 },
      weights: null,
    },
    weights: JSON.stringify({ values: TABLE5_WEIGHTS, groups: QUANTITIES.map((q) => q[1]) }),
    glods_state: null,
    evaluations,
    status: 'finished',
    finish_message: 'budget of 431 evaluations reached',
    workers: 1,
    created: 1_765_700_000_000,
    updated: 1_765_700_600_000,
  };
}

/**
 * A larger synthetic record for drawing checks: the fixture's reference run and `n` GLODS points
 * drawn from a seeded generator (not physics: DP, P and f follow simple made-up shapes so that
 * the plots have the spread of the paper's Figure 22 — most points penalised, a few derailed).
 */
export function syntheticRecord(n: number, seed = 7): StudyRecord {
  const record = fixtureRecord();
  let state = seed;
  const next = () => ((state = (state * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
  const evaluations: EvaluationRecord[] = [record.evaluations[FIXTURE.reference]!];
  for (let id = 0; id < n; id += 1) {
    const u = [next(), next(), next(), next()];
    const x = [0.1e6 + 1.8e6 * u[0]!, 0.1e6 + 1.8e6 * u[1]!, 0.1e6 + 1.8e6 * u[2]!, u[3]!];
    const nca = u[3]!;
    const dp = 0.9 + 0.8 * (u[0]! - 0.9) ** 2 + 0.6 * (u[1]! - 0.2) ** 2 + 0.3 * nca ** 2 + 0.05 * next();
    const scale = 0.55 + 0.35 * dp + 0.2 * nca;
    const table = cvTable(scale);
    // P: the sum of the excesses over the limits (a made-up shape, consistent with the table).
    const penalty = table.rows.reduce((sum, row) => sum + Math.max(0, row.tangent.ratio - 1) + Math.max(0, row.curve.ratio - 1), 0) * 40;
    const derailed = next() < 0.03;
    const failed = !derailed && next() < 0.005;
    const base = { id, role: 'glods' as const, x };
    if (derailed) {
      evaluations.push(evaluation({ ...base, f: Infinity, dp: Infinity, speed: 29.3 + 9.6 * nca, penalty: NaN, derailed: true, derailment_reason: 'wheel unloaded, wheelset 1 right' }));
    } else if (failed) {
      evaluations.push(evaluation({ ...base, failed: 'the solver crashed', wall_ms: 0, steps: 0 }));
    } else {
      evaluations.push(evaluation({ ...base, f: 0.5 * dp - 0.5 * nca + penalty * 1.17, dp, speed: 29.3 + 9.6 * nca, penalty, cv_table: table }));
    }
  }
  record.evaluations = evaluations;
  record.key = `synthetic-${n}-${seed}`;
  record.name = `Synthetic record, ${n} GLODS points`;
  return record;
}
