// The pure part of the results views (web/results-data.ts): the non-dominated front of
// (min DP, max NCA), the sorted cost distribution of paper Figure 22 with +∞ / NaN counted,
// the Table 8 selection, the ratio colour classes and the CSV / JSON exports — on hand cases
// and on the fixture of tests/unit/results-fixture.ts (paper Table 5 and Table 8 numbers).

import { describe, expect, it } from 'vitest';
import {
  budgetOf,
  classify,
  costDistribution,
  cvColumns,
  cvRows,
  dominates,
  evaluationsCsv,
  normalise,
  paretoFront,
  parseStudyRecord,
  ratioClass,
  recordJson,
  scatterData,
  table8,
  weightsOf,
  type ObjectivePoint,
} from '../../web/results-data';
import { FIXTURE, TABLE5_CV, TABLE5_WEIGHTS, fixtureRecord } from './results-fixture';

/** Splits one CSV line into fields (RFC 4180 quotes). */
function fields(line: string): string[] {
  const out: string[] = [];
  let field = '';
  let quoted = false;
  for (let i = 0; i < line.length; i += 1) {
    const c = line[i]!;
    if (quoted) {
      if (c === '"' && line[i + 1] === '"') {
        field += '"';
        i += 1;
      } else if (c === '"') quoted = false;
      else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') {
      out.push(field);
      field = '';
    } else field += c;
  }
  out.push(field);
  return out;
}

const p = (dp: number, nca: number, index: number): ObjectivePoint => ({ dp, nca, index });
const ids = (points: ObjectivePoint[]) => points.map((q) => q.index);

describe('paretoFront (minimise DP, maximise NCA)', () => {
  it('keeps the trade-off points and drops the dominated ones', () => {
    // 1 (dp 1, nca 0) and 3 (dp 2, nca 0.5) and 5 (dp 4, nca 1) trade off; 2 (dp 1.5, nca 0)
    // is dominated by 1, 4 (dp 3, nca 0.4) by 3.
    const front = paretoFront([p(1, 0, 1), p(1.5, 0, 2), p(2, 0.5, 3), p(3, 0.4, 4), p(4, 1, 5)]);
    expect(ids(front)).toEqual([1, 3, 5]);
    for (const dominated of [p(1.5, 0, 2), p(3, 0.4, 4)]) {
      expect(front.some((q) => dominates(q, dominated)), `point ${dominated.index} is dominated by a front point`).toBe(true);
    }
  });

  it('sorts the front by NCA, along which DP rises', () => {
    const front = paretoFront([p(4, 1, 0), p(1, 0, 1), p(2, 0.5, 2)]);
    expect(front.map((q) => [q.nca, q.dp])).toEqual([[0, 1], [0.5, 2], [1, 4]]);
  });

  it('treats ties: equal DP keeps the higher NCA, equal NCA the lower DP, identical points both', () => {
    expect(ids(paretoFront([p(2, 0.3, 0), p(2, 0.6, 1)]))).toEqual([1]);
    expect(ids(paretoFront([p(2, 0.6, 0), p(1, 0.6, 1)]))).toEqual([1]);
    expect(ids(paretoFront([p(1, 0.5, 0), p(1, 0.5, 1), p(3, 0.2, 2)]))).toEqual([0, 1]);
  });

  it('leaves out non-finite points and gives an empty front for no points', () => {
    expect(ids(paretoFront([p(Infinity, 1, 0), p(NaN, 0.5, 1), p(2, 0.1, 2)]))).toEqual([2]);
    expect(paretoFront([])).toEqual([]);
  });

  it('no front point is dominated by any point, and every other point is (random sets)', () => {
    // A deterministic LCG so the case is reproducible.
    let seed = 12345;
    const next = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
    for (let trial = 0; trial < 20; trial += 1) {
      const points = Array.from({ length: 40 }, (_v, index) => p(Math.round(next() * 20) / 4, Math.round(next() * 10) / 10, index));
      const front = paretoFront(points);
      const onFront = new Set(ids(front));
      for (const point of points) {
        const dominated = points.some((other) => dominates(other, point));
        expect(onFront.has(point.index), `point ${point.index} (${point.dp}, ${point.nca}) dominated=${dominated}`).toBe(!dominated);
      }
    }
  });
});

describe('the sorted cost distribution (Figure 22)', () => {
  it('sorts the finite f of the GLODS evaluations and counts derailed and failed ones', () => {
    const d = costDistribution(fixtureRecord().evaluations);
    expect(d.points.map((q) => q.f)).toEqual([0.237, 0.31, 0.446, 12.5]);
    expect(d.points.map((q) => q.rank)).toEqual([1, 2, 3, 4]);
    expect(d.points.map((q) => q.kind)).toEqual(['feasible', 'feasible', 'feasible', 'infeasible']);
    expect(d.points[0]!.index).toBe(FIXTURE.optimal);
    expect(d.derailed).toBe(1);
    expect(d.failed).toBe(1);
    expect(d.nonPositive).toBe(0);
    // The reference run is drawn as a line, not ranked (Table 8: f = 104.202).
    expect(d.reference).toBe(104.202);
  });

  it('counts f ≤ 0 (not drawable on a log axis) and keeps the order of equal f', () => {
    const record = fixtureRecord();
    record.evaluations[FIXTURE.initial]!.f = -0.05;
    record.evaluations[FIXTURE.good]!.f = 0.237;
    const d = costDistribution(record.evaluations);
    expect(d.nonPositive).toBe(1);
    expect(d.points.map((q) => q.index)).toEqual([FIXTURE.initial, FIXTURE.optimal, FIXTURE.good, FIXTURE.infeasible]);
  });

  it('classifies: derailed (f = +∞), failed (NaN), infeasible (P > 0), feasible', () => {
    const e = fixtureRecord().evaluations;
    expect(e.map(classify)).toEqual(['infeasible', 'feasible', 'feasible', 'infeasible', 'derailed', 'failed', 'feasible']);
  });
});

describe('the DP–NCA scatter', () => {
  it('draws every finite evaluation and puts the front through the feasible ones', () => {
    const s = scatterData(fixtureRecord().evaluations);
    expect(s.points.map((q) => q.index)).toEqual([0, 1, 2, 3, 6]);
    expect(s.undrawn).toBe(2);
    expect(s.frontOf).toBe('feasible');
    // Feasible: initial (1.392, 0.5), optimal (1.099, 0.625), good (1.12, 0.25): the optimal
    // dominates both others.
    expect(ids(s.front)).toEqual([FIXTURE.optimal]);
  });

  it('falls back to the front of all points while none is feasible', () => {
    const record = fixtureRecord();
    for (const e of record.evaluations) if (Number.isFinite(e.penalty)) e.penalty = 1;
    const s = scatterData(record.evaluations);
    expect(s.frontOf).toBe('all');
    // (1.099, 0.625) optimal and (1.6, 0.75) infeasible trade off; the reference (1.0, 0) too.
    expect(ids(s.front)).toEqual([FIXTURE.reference, FIXTURE.optimal, FIXTURE.infeasible]);
  });
});

describe('Table 8 and Figure 23', () => {
  it('selects Initial (first GLODS id), Optimal (lowest f) and Original (reference run)', () => {
    const [initial, optimal, original] = table8(fixtureRecord());
    expect([initial!.index, optimal!.index, original!.index]).toEqual([FIXTURE.initial, FIXTURE.optimal, FIXTURE.reference]);
    expect([initial!.f, optimal!.f, original!.f]).toEqual([0.446, 0.237, 104.202]);
    expect([initial!.speed, optimal!.speed, original!.speed]).toEqual([36.88, 38.54, 29.3]);
    expect([initial!.number, optimal!.number, original!.number]).toEqual(['1', '2', 'reference']);
    expect(optimal!.x).toEqual([1.893e6, 0.325e6, 1.163e6, 0.625]);
  });

  it('takes the first GLODS evaluation by id, whatever the arrival order, and x⁰ before the reference ran', () => {
    const record = fixtureRecord();
    record.evaluations = [record.evaluations[FIXTURE.good]!, record.evaluations[FIXTURE.optimal]!, record.evaluations[FIXTURE.initial]!];
    const [initial, optimal, original] = table8(record);
    expect(initial!.index).toBe(2);
    expect(optimal!.index).toBe(1);
    expect(original!.index).toBeNull();
    expect(original!.x).toEqual([1e6, 1e6, 1e6, 0]);
    expect(original!.nca).toBe(0);
    expect(original!.f).toBeNaN();
  });

  it('normalises x by the design bounds', () => {
    const record = fixtureRecord();
    const n = normalise([1.893e6, 0.325e6, 1.163e6, 0.625], record.design);
    // (1.893e6 − 0.1e6) / 1.8e6 = 0.99611…, (0.325 − 0.1) / 1.8 = 0.125, (1.163 − 0.1) / 1.8 = 0.59055…
    const expected = [0.9961111, 0.125, 0.5905556, 0.625];
    n.forEach((value, k) => expect(value, `x${k + 1}: ${value} vs ${expected[k]}`).toBeCloseTo(expected[k]!, 6));
  });
});

describe('the CV table (Table 5)', () => {
  it('colours ratios: green below 0.8, amber 0.8 to 1, red above 1', () => {
    expect([0, 0.5, 0.7999].map(ratioClass)).toEqual(['cv-ok', 'cv-ok', 'cv-ok']);
    expect([0.8, 0.95, 1].map(ratioClass)).toEqual(['cv-near', 'cv-near', 'cv-near']);
    expect([1.0001, 3, Infinity].map(ratioClass)).toEqual(['cv-over', 'cv-over', 'cv-over']);
    expect(ratioClass(NaN)).toBe('cv-none');
  });

  it('gives 16 rows with value, limit, ratio, the Table 5 weights and the class', () => {
    const record = fixtureRecord();
    const rows = cvRows(record.evaluations[FIXTURE.reference]!.cv_table!, weightsOf(record));
    expect(rows).toHaveLength(16);
    // Row 3 (ÿ*s F): 0.762 / 3.0 = 0.254 tangent, 2.05 / 2.6 = 0.788 curve; weights 0.378, 0.393.
    expect(rows[2]!.tangent.ratio).toBeCloseTo(0.254, 6);
    expect(rows[2]!.curve.className).toBe('cv-ok');
    expect([rows[2]!.tangent.weight, rows[2]!.curve.weight]).toEqual(TABLE5_WEIGHTS[2]);
    // Row 4 curve × 1.25: 2.171 · 1.25 / 2.6 = 1.0438 → red, fails.
    expect(rows[3]!.curve.ratio).toBeCloseTo((2.171 * 1.25) / 2.6, 9);
    expect(rows[3]!.curve.className).toBe('cv-over');
    expect(rows[3]!.curve.pass).toBe(false);
    // Row 15 curve: 1.329 / 1.5 = 0.886 → amber.
    expect(rows[14]!.curve.className).toBe('cv-near');
    expect(rows.map((r) => r.group)).toEqual([...Array(6).fill('safety'), ...Array(10).fill('ride')]);
  });

  it('reads the solver\'s "inf" / "nan" cell values and falls back to the study weights', () => {
    const record = fixtureRecord();
    const table = record.evaluations[FIXTURE.initial]!.cv_table!;
    (table.rows[0]!.tangent as unknown as Record<string, unknown>).value = 'inf';
    (table.rows[0]!.tangent as unknown as Record<string, unknown>).ratio = 'inf';
    record.weights = null;
    expect(weightsOf(record)).toBeNull();
    const rows = cvRows(table, weightsOf(record));
    expect(rows[0]!.tangent.value).toBe(Infinity);
    expect(rows[0]!.tangent.className).toBe('cv-over');
    expect(rows[0]!.tangent.weight).toBeNaN();
  });
});

describe('exports', () => {
  it('writes one CSV row per evaluation with the 32 CV columns and "inf" for +∞', () => {
    const record = fixtureRecord();
    const lines = evaluationsCsv(record).trimEnd().split('\n');
    const header = fields(lines[0]!);
    expect(header.slice(0, 6)).toEqual(['id', 'role', 'x1_k_PS_long_N_per_m', 'x2_k_PS_lat_N_per_m', 'x3_k_SS_lat_N_per_m', 'x4_NCA_m_per_s2']);
    expect(new Set(header).size, 'column names are unique').toBe(header.length);
    expect(header.slice(6, 15)).toEqual(['f', 'DP', 'NCA_m_per_s2', 'speed_m_per_s', 'P', 'derailed', 'derailment_reason', 'failed', 'wall_ms']);
    expect(header.slice(15)).toEqual(cvColumns(16));
    expect(header.slice(15)).toHaveLength(32);
    expect(header.slice(15, 17)).toEqual(['CV1_tangent', 'CV1_curve']);
    expect(lines).toHaveLength(1 + record.evaluations.length);
    const rows = lines.slice(1).map(fields);
    for (const row of rows) expect(row, lines.join('\n')).toHaveLength(header.length);
    const derailed = rows[FIXTURE.derailed]!;
    expect(derailed[header.indexOf('derailment_reason')]).toBe('flange climbing, wheelset 1 left, s = 212.4 m');
    expect(derailed[header.indexOf('f')]).toBe('inf');
    expect(derailed[header.indexOf('DP')]).toBe('inf');
    expect(derailed[header.indexOf('derailed')]).toBe('true');
    expect(derailed[header.indexOf('CV1_tangent')]).toBe('');
    const reference = rows[FIXTURE.reference]!;
    expect(reference[0]).toBe('');
    expect(reference[1]).toBe('reference');
    expect(Number(reference[header.indexOf('CV3_curve')])).toBe(TABLE5_CV[2]![1]);
    expect(rows[FIXTURE.failed]![header.indexOf('f')]).toBe('nan');
    expect(rows[FIXTURE.optimal]![0]).toBe('1');
  });

  it('quotes text with commas and writes -inf', () => {
    const record = fixtureRecord();
    record.evaluations[FIXTURE.good]!.dp = -Infinity;
    const csv = evaluationsCsv(record);
    expect(csv).toContain('"flange climbing, wheelset 1 left, s = 212.4 m"');
    expect(fields(csv.split('\n')[1 + FIXTURE.good]!)[7]).toBe('-inf');
  });

  it('round-trips the StudyRecord through its JSON, ±∞ and NaN included', () => {
    const record = fixtureRecord();
    const text = recordJson(record);
    expect(text).toContain('"f":"inf"');
    expect(text).toContain('"f":"nan"');
    const back = parseStudyRecord(text);
    expect(back.evaluations[FIXTURE.derailed]!.f).toBe(Infinity);
    expect(back.evaluations[FIXTURE.failed]!.f).toBeNaN();
    expect(back).toEqual(record);
  });

  it('keeps fields it does not know (a later run\'s budget) and reads the run\'s budget first', () => {
    const record = Object.assign(fixtureRecord(), { budget: 20, elapsed_ms: 61_000 });
    const back = parseStudyRecord(recordJson(record));
    expect(back).toEqual(record);
    expect(budgetOf(back)).toBe(20);
    expect(budgetOf(fixtureRecord())).toBe(431);
  });

  it('refuses a damaged results file naming the field', () => {
    const record = JSON.parse(recordJson(fixtureRecord())) as { evaluations: { x: number[]; f: unknown }[]; design: { variables: unknown[] } };
    record.evaluations[2]!.x = [1, 2, 3];
    expect(() => parseStudyRecord(JSON.stringify(record))).toThrow('evaluations[2].x: expected 4 numbers (one per design variable), got 3');
    record.evaluations[2]!.x = [1, 2, 3, 4];
    record.evaluations[1]!.f = 'big';
    expect(() => parseStudyRecord(JSON.stringify(record))).toThrow('evaluations[1].f: expected a number, got "big"');
    expect(() => parseStudyRecord('{"design": 3}')).toThrow('design: expected the study design object');
    expect(() => parseStudyRecord('[1,')).toThrow(/^not JSON/);
  });
});
