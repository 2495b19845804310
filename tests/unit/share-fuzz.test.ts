// Random links into the page's link decoder (web/share.ts decodeShare) and into the worker's whole
// link opening (worker/open-link.ts on the real wasm: decode, page limits, validation, design,
// track): random text, random base64url data, truncated and mutated real links (study-only and
// with evaluations), well-packed random JSON and garbage, deep nesting, and deflate bombs. Every
// case must end in a study or a typed error with a message — no exception, no solver crash
// (wasm "unreachable"), nothing over the output limit — within CASE_LIMIT_MS. Seeded: a failure
// names its seed and case. Runs for FUZZ_MS (default 8 s; RAILOPT_FUZZ_MS=600000 for a longer
// campaign, RAILOPT_FUZZ_SEED to replay) and prints the counts per kind of case.

import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { beforeAll, describe, expect, it } from 'vitest';
import { loadSolver } from '../../worker/load';
import type { SolverApi } from '../../worker/dispatch';
import { openLink } from '../../worker/open-link';
import {
  MAX_STUDY_BYTES,
  base64urlEncode,
  crc32,
  decodeShare,
  encodeShare,
  encodeStudy,
  packLink,
  type ShareErrorKind,
} from '../../web/share';
import type { StudyRecord } from '../../web/records';

const ROOT = path.resolve(import.meta.dirname, '../..');
const WASM = path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm');
const FUZZ_MS = Number(process.env.RAILOPT_FUZZ_MS ?? 8_000);
const SEED = Number(process.env.RAILOPT_FUZZ_SEED ?? 20_251_218);
const CASE_LIMIT_MS = 1_000;
const KINDS: ShareErrorKind[] = ['empty', 'foreign', 'version', 'too_large', 'base64', 'compression', 'checksum', 'utf8', 'json', 'not_object', 'schema', 'results', 'unreadable'];

/** xorshift32: small, seeded, the same on every machine. */
function rng(seed: number): () => number {
  let state = seed >>> 0 || 1;
  return () => {
    state ^= state << 13;
    state >>>= 0;
    state ^= state >>> 17;
    state ^= state << 5;
    state >>>= 0;
    return state / 0x1_0000_0000;
  };
}

let solver: SolverApi;
let studyText = '';
let s2Fragment = '';
let bombBlock: Buffer;

beforeAll(async () => {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run "npm run build" first`);
  solver = await loadSolver(await WebAssembly.compile(readFileSync(WASM)));
  studyText = solver.default_study();
  const design = solver.study_design(studyText);
  const evaluations = Array.from({ length: 12 }, (_, id) => ({
    id, role: 'glods' as const, x: design.original_x.map((v) => v * (1 + id / 100)), f: 1 / (id + 1), dp: 0.5, nca: 1.1, speed: 40,
    penalty: 0, derailed: false, derailment_reason: null, failed: null, cv_table: null, wall_ms: 1, steps: 1,
  }));
  const record: StudyRecord = {
    key: 'k', name: 'n', study: studyText, design, weights: null, glods_state: null, evaluations, status: 'finished',
    finish_message: 'evaluation budget of 12 spent', workers: 1, created: 0, updated: 0, budget: 12,
  };
  s2Fragment = encodeShare(studyText, record).fragment;
  bombBlock = zlib.deflateRawSync(Buffer.alloc(1 << 20), { level: 9, finishFlush: zlib.constants.Z_FULL_FLUSH });
});

function packed(raw: Uint8Array, version: number, crc = crc32(raw)): string {
  const body = zlib.deflateRawSync(raw);
  const out = new Uint8Array(body.length + 4);
  out.set(body);
  new DataView(out.buffer).setUint32(body.length, crc);
  return `s${version}.` + base64urlEncode(out);
}

function randomJson(next: () => number, depth: number): unknown {
  const pick = Math.floor(next() * (depth > 4 ? 5 : 8));
  switch (pick) {
    case 0: return null;
    case 1: return next() < 0.5;
    case 2: return (next() - 0.5) * 10 ** Math.floor(next() * 40 - 20);
    case 3: return 'x'.repeat(Math.floor(next() * 20));
    case 4: return Math.floor(next() * 10);
    case 5: return Array.from({ length: Math.floor(next() * 6) }, () => randomJson(next, depth + 1));
    default: {
      const keys = ['schema', 'study', 'evaluations', 'vehicle', 'bodies', 'track', 'name', 'status', 'weights', 'budget'];
      return Object.fromEntries(Array.from({ length: Math.floor(next() * 5) }, () => [keys[Math.floor(next() * keys.length)]!, randomJson(next, depth + 1)]));
    }
  }
}

const B64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';

/** One random fragment and the name of its kind. */
function randomCase(next: () => number): [string, string] {
  const int = (n: number) => Math.floor(next() * n);
  const real = () => (next() < 0.5 ? encodeStudy(studyText) : s2Fragment);
  switch (int(11)) {
    case 0:
      return ['random text', Array.from({ length: int(200) }, () => String.fromCharCode(int(0x3000))).join('')];
    case 1:
      return ['random base64url data', `s${1 + int(2)}.` + Array.from({ length: int(3000) }, () => B64[int(64)]).join('')];
    case 2: {
      const link = real();
      return ['truncated real link', link.slice(0, int(link.length))];
    }
    case 3: {
      const chars = [...real()];
      for (let k = 1 + int(4); k > 0; k -= 1) {
        const at = int(chars.length);
        const op = int(3);
        if (op === 0) chars[at] = B64[int(64)]!;
        else if (op === 1) chars.splice(at, 1);
        else chars.splice(at, 0, B64[int(64)]!);
      }
      return ['mutated real link', chars.join('')];
    }
    case 4: {
      const doc = next() < 0.5 ? randomJson(next, 0) : { schema: 1, ...(randomJson(next, 0) as object) };
      return ['packed random JSON', packed(new TextEncoder().encode(JSON.stringify(doc)), 1 + int(2))];
    }
    case 5:
      return ['packed garbage bytes', packed(Uint8Array.from({ length: int(500) }, () => int(256)), 1 + int(2))];
    case 6: {
      const study = JSON.parse(studyText) as Record<string, unknown>;
      const keys = Object.keys(study);
      const key = keys[int(keys.length)]!;
      study[key] = randomJson(next, 2);
      const text = JSON.stringify(study);
      return ['real study, one part random', next() < 0.5 ? packed(new TextEncoder().encode(text), 1) : packLink(2, JSON.stringify({ study: text, evaluations: [randomJson(next, 3)] }))];
    }
    case 7: {
      const depth = 1000 + int(200_000);
      return ['deep nesting', packed(new TextEncoder().encode('['.repeat(depth) + ']'.repeat(depth)), 1 + int(2))];
    }
    case 8: {
      const mib = 5 + int(1020);
      const parts = Array.from({ length: mib }, () => bombBlock);
      const out = Buffer.concat([...parts, zlib.deflateRawSync(Buffer.alloc(0)), Buffer.alloc(4)]);
      return ['deflate bomb', `s${1 + int(2)}.` + base64urlEncode(out)];
    }
    case 9: {
      // Numbers changed in place: a well-packed study that reaches the solver's validation.
      const chars = [...studyText];
      const spots = ['0', '9', '-', 'e9', 'e-9', '.5', '1e308', '0.0'];
      for (let k = 1 + int(5); k > 0; k -= 1) {
        const at = int(chars.length);
        if (/[0-9]/.test(chars[at]!)) chars[at] = spots[int(spots.length)]!;
      }
      return ['real study, numbers changed', packed(new TextEncoder().encode(chars.join('')), 1)];
    }
    default:
      return ['wrong CRC', packed(new TextEncoder().encode(studyText), 1, int(2 ** 32))];
  }
}

describe('random links', () => {
  it('always give a study or a typed error, never an exception, a crash or a hang', () => {
    const next = rng(SEED);
    const counts = new Map<string, { cases: number; ok: number; errors: number }>();
    const outcomes = new Map<string, number>();
    let slowest = 0;
    let cases = 0;
    const started = performance.now();
    while (performance.now() - started < FUZZ_MS) {
      const [kind, fragment] = randomCase(next);
      const label = `seed ${SEED}, case ${cases} (${kind})`;
      const t0 = performance.now();
      let decoded: ReturnType<typeof decodeShare>;
      try {
        decoded = decodeShare(fragment);
      } catch (error) {
        throw new Error(`${label}: decodeShare threw ${String(error)}`);
      }
      if (decoded.ok) {
        expect(new TextEncoder().encode(decoded.link.study).length, label).toBeLessThanOrEqual(MAX_STUDY_BYTES);
      } else {
        expect(KINDS, label).toContain(decoded.error.kind);
        expect(decoded.error.kind, `${label}: ${decoded.error.message}`).not.toBe('unreadable');
        expect(decoded.error.message.length, label).toBeGreaterThan(10);
      }
      // The whole opening, on the real solver, for the links that decode.
      let opened: ReturnType<typeof openLink> | null = null;
      if (decoded.ok) {
        opened = openLink(solver, fragment);
        if (!opened.ok) {
          expect(opened.message, label).not.toMatch(/unreachable|RuntimeError|cannot be opened \(/);
          expect(opened.message.length, label).toBeGreaterThan(10);
        }
      }
      const ms = performance.now() - t0;
      slowest = Math.max(slowest, ms);
      expect(ms, `${label}: ms`).toBeLessThan(CASE_LIMIT_MS);
      const count = counts.get(kind) ?? { cases: 0, ok: 0, errors: 0 };
      count.cases += 1;
      if (opened?.ok) count.ok += 1;
      else count.errors += 1;
      counts.set(kind, count);
      const outcome = decoded.ok ? (opened!.ok ? 'opened' : 'refused by the page or the solver') : decoded.error.kind;
      outcomes.set(outcome, (outcomes.get(outcome) ?? 0) + 1);
      cases += 1;
    }
    console.log(
      `${cases} random links in ${((performance.now() - started) / 1000).toFixed(1)} s (seed ${SEED}), slowest ${slowest.toFixed(0)} ms\n` +
        [...counts].map(([kind, c]) => `  ${kind}: ${c.cases} (opened ${c.ok}, refused ${c.errors})`).join('\n') +
        '\n  outcomes: ' + [...outcomes].map(([o, n]) => `${o} ${n}`).join(', '),
    );
    expect(cases).toBeGreaterThan(100);
    expect(outcomes.get('opened') ?? 0, 'some mutated links still open').toBeGreaterThan(0);
  }, FUZZ_MS + 30_000);
});
