// The text of the results tables (web/results-tables.ts): numbers as an engineer reads them in
// Table 8 (1.893 × 10⁶ N/m), ±∞ and missing values in words, and the evaluation list ordered
// by f with the derailed (+∞) and failed (no value) ones last.

import { describe, expect, it } from 'vitest';
import { kindText, num, pickerOptions, withUnit, withUnitAt } from '../../web/results-tables';
import { FIXTURE, fixtureRecord } from './results-fixture';

describe('numbers in the tables', () => {
  it('writes large and small values with a power of ten, others with 4 significant digits', () => {
    // Table 8: 1.893 10⁶ N/m, 0.325 10⁶ N/m (written 3.25 × 10⁵), f = 0.237, 104.202.
    expect(withUnit(1.893e6, 'N/m')).toBe('1.893 × 10⁶ N/m');
    expect(num(0.325e6)).toBe('3.25 × 10⁵');
    expect(num(0.237)).toBe('0.237');
    expect(num(104.202)).toBe('104.2');
    expect(num(0.00042)).toBe('4.2 × 10⁻⁴');
    expect(num(0)).toBe('0');
    expect(num(Infinity)).toBe('+∞');
    expect(num(-Infinity)).toBe('−∞');
    expect(num(NaN)).toBe('—');
    expect(withUnit(NaN, 'N/m')).toBe('—');
  });

  it('writes a Table 8 row with the power of ten of the upper bound, as the paper does', () => {
    // Table 8, k_PS,lat: 1 × 10⁶, 0.325 × 10⁶, 1 × 10⁶ N/m (upper bound 1.9 × 10⁶).
    expect([1e6, 0.325e6, 1.893e6].map((v) => withUnitAt(v, 'N/m', 1.9e6))).toEqual(['1 × 10⁶ N/m', '0.325 × 10⁶ N/m', '1.893 × 10⁶ N/m']);
    expect(withUnitAt(0.625, 'm/s²', 1)).toBe('0.625 m/s²');
    expect(withUnitAt(NaN, 'N/m', 1.9e6)).toBe('—');
  });
});

describe('the evaluation list', () => {
  it('orders by f: finite ascending, then derailed (+∞), then failed', () => {
    const record = fixtureRecord();
    const options = pickerOptions(record.evaluations);
    expect(options.map((o) => o.index)).toEqual([
      FIXTURE.optimal, FIXTURE.good, FIXTURE.initial, FIXTURE.infeasible, FIXTURE.reference, FIXTURE.derailed, FIXTURE.failed,
    ]);
    expect(options[0]!.text).toBe('no. 2 — f = 0.237 — feasible');
    expect(options[4]!.text).toBe('reference — f = 104.2 — infeasible (P > 0)');
    expect(options[5]!.text).toBe('no. 4 — f = +∞ — derailed');
    expect(kindText(record.evaluations[FIXTURE.failed]!)).toBe('failed');
  });
});
