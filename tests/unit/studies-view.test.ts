// The studies view's pure helpers (web/studies.ts): the wall-time estimate of a plan on W
// workers, the CSV of a table (RFC 4180 quoting), json_f64's "inf"/"nan" strings as numbers and
// durations in words.

import { describe, expect, it } from 'vitest';
import { duration, estimateSeconds, numberOf, tableCsv } from '../../web/studies';
import type { StudyCasePlan } from '../../worker/protocol';

const plan = (simulated: number[]): StudyCasePlan[] =>
  simulated.map((s, index) => ({ name: `c${index}`, study: '{}', length_m: 37 * s, speed_mps: 37, simulated_s: s }));

describe('studies view helpers', () => {
  it('estimates the wall time as the larger of the longest case and the total over the workers', () => {
    // 6 cases of 10 s simulated (60 s in all) at 6 simulated s per s on one worker: 10 s.
    expect(estimateSeconds(plan([10, 10, 10, 10, 10, 10]), 1, 6)).toBeCloseTo(10, 12);
    expect(estimateSeconds(plan([10, 10, 10, 10, 10, 10]), 3, 1)).toBeCloseTo(20, 12);
    // More workers than cases: the cases' count limits the parallelism; one long case bounds it.
    expect(estimateSeconds(plan([30, 6]), 8, 1)).toBeCloseTo(30, 12);
    expect(estimateSeconds([], 4, 1)).toBe(0);
  });

  it('writes a table as CSV, quoting cells with commas, quotes and line breaks', () => {
    const csv = tableCsv({ header: ['i', 'CV'], rows: [['1', 'ÿ+s W1'], ['2', 'a, "b"']] });
    expect(csv).toBe('i,CV\n1,ÿ+s W1\n2,"a, ""b"""\n');
  });

  it('reads json_f64 strings and words durations', () => {
    expect(numberOf('inf')).toBe(Infinity);
    expect(numberOf('-inf')).toBe(-Infinity);
    expect(numberOf('nan')).toBeNaN();
    expect(numberOf(2.5)).toBe(2.5);
    expect(duration(42)).toBe('42 s');
    expect(duration(600)).toBe('10 min');
    expect(duration(7200)).toBe('2.0 h');
  });
});
