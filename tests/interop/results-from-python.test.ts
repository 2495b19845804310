// A results JSON written by `python -m railopt.ray --results` (python/railopt/results.py) opens
// with the page's reader (web/results-data.ts parseStudyRecord, what "Open results JSON…"
// calls): every field checked, the evaluations in id order with their CV tables, the GLODS
// state kept, and exported again (recordJson) without loss.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { parseStudyRecord, recordJson } from '../../web/results-data';

const file = process.env.RAILOPT_RESULTS_JSON;

describe('a results JSON from a Ray run', () => {
  it('opens in the page and exports again unchanged', () => {
    if (!file) throw new Error('RAILOPT_RESULTS_JSON: the path of the results file to open');
    const text = readFileSync(file, 'utf8');
    const record = parseStudyRecord(text);
    const raw = JSON.parse(text);
    expect(record.evaluations.length).toBe(raw.evaluations.length);
    expect(record.evaluations.length).toBeGreaterThan(0);
    // the original design's evaluation first (role reference, outside the budget), as the page keeps it
    const [reference, ...glods] = record.evaluations;
    expect(reference?.role).toBe('reference');
    expect(reference?.id).toBeNull();
    expect(reference?.x).toEqual(record.design.original_x);
    glods.forEach((evaluation, k) => {
      expect(evaluation.role).toBe('glods');
      expect(evaluation.id).toBe(k);
      expect(Number.isFinite(evaluation.f) || evaluation.derailed || evaluation.failed !== null).toBe(true);
      expect(evaluation.cv_table?.rows.length ?? 0).toBeGreaterThan(0);
    });
    expect(record.design.variables.length).toBe(record.design.original_x.length);
    expect(record.glods_state).toBe(raw.glods_state);
    expect(record.status).toBe('finished');
    expect(JSON.parse(recordJson(parseStudyRecord(recordJson(record))))).toEqual(JSON.parse(recordJson(record)));
  });
});
