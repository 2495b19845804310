// The study-link codec (web/share.ts): exact round trips of many generated studies, and typed
// errors — never an exception — for damaged, foreign and random fragments.

import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { minifyJson, prettyJson } from '../../web/json-text';
import {
  LINK_PREFIX,
  MAX_STUDY_BYTES,
  base64urlDecode,
  base64urlEncode,
  crc32,
  decodeStudy,
  encodeBytes,
  encodeStudy,
  type DecodeResult,
  type ShareErrorKind,
} from '../../web/share';

const KINDS: ShareErrorKind[] = ['empty', 'foreign', 'version', 'too_large', 'base64', 'compression', 'checksum', 'utf8', 'json', 'not_object', 'schema', 'results', 'unreadable'];

/** A decode result that is a typed error with a readable message. */
function expectTypedError(result: DecodeResult): void {
  expect(result.ok).toBe(false);
  if (!result.ok) {
    expect(KINDS).toContain(result.error.kind);
    expect(result.error.message.length).toBeGreaterThan(10);
  }
}

const real = fc.double({ noNaN: true, noDefaultInfinity: true });
const vector = fc.tuple(real, real, real);
const group = fc.constantFrom('ps_long', 'ps_lat', 'ps_vert', 'ss_long', 'ss_lat', 'ss_vert');
const text = fc.string({ unit: 'binary', maxLength: 40 });

/** Study-shaped documents (schema 1 layout), with free text, extreme numbers and a u64 seed. */
const studyText = fc
  .record({
    study: fc.record({
      schema: fc.constant(1),
      name: fc.string({ unit: 'grapheme', maxLength: 30 }),
      description: text,
      vehicle: fc.record({
        bodies: fc.array(
          fc.record({ name: text, role: fc.constantFrom('carbody', 'bogie', 'wheelset'), mass: real, inertia: vector, centre_of_mass: vector }),
          { maxLength: 8 },
        ),
        spring_dampers: fc.array(
          fc.record({ name: text, group, body_i: text, body_j: text, k: real, c: real, free_length: real, point_i: vector, point_j: vector }),
          { maxLength: 40 },
        ),
      }),
      track: fc.record({
        sections: fc.array(
          fc.oneof(
            fc.record({ kind: fc.constant('tangent'), length: real }),
            fc.record({ kind: fc.constant('transition'), length: real, end_curvature: real, end_cant: real }),
            fc.record({ kind: fc.constant('curve'), radius: real, length: real, cant: real, direction: fc.constantFrom('left', 'right') }),
          ),
          { maxLength: 10 },
        ),
        repeats: fc.nat(),
        gauge: real,
      }),
      design_variables: fc.array(
        fc.oneof(
          fc.record({ kind: fc.constant('suspension'), group, property: fc.constantFrom('k', 'c'), lower: real, upper: real }),
          fc.record({ kind: fc.constant('nca'), lower: real, upper: real }),
        ),
        { maxLength: 6 },
      ),
      optimiser: fc.record({ budget: fc.nat(), seed: fc.constant('__SEED__') }),
      extra: fc.jsonValue({ maxDepth: 3 }),
    }),
    seed: fc.bigInt({ min: 0n, max: 2n ** 64n - 1n }),
  })
  .map(({ study, seed }) => JSON.stringify(study, null, 2).replace('"__SEED__"', seed.toString()));

describe('study links', () => {
  it('round-trip generated studies exactly, token for token', () => {
    fc.assert(
      fc.property(studyText, (original) => {
        const fragment = encodeStudy(original);
        expect(fragment.startsWith(LINK_PREFIX)).toBe(true);
        expect(fragment).toMatch(/^s1\.[A-Za-z0-9_-]+$/);
        const decoded = decodeStudy('#' + fragment);
        expect(decoded).toEqual({ ok: true, study: minifyJson(original) });
        if (decoded.ok) expect(prettyJson(decoded.study)).toBe(original);
      }),
      { numRuns: 300 },
    );
  });

  it('keep 64-bit seeds and number spellings that JSON.parse would round', () => {
    const original = '{"schema":1,"optimiser":{"seed":18446744073709551615},"k":1.9e6,"c":1000000.0}';
    const decoded = decodeStudy(encodeStudy(original));
    expect(decoded).toEqual({ ok: true, study: original });
  });

  it('give a typed error, never an exception, for damaged links', () => {
    const damage = fc.oneof(
      fc.record({ op: fc.constant('truncate' as const), at: fc.nat(), ch: fc.constant('') }),
      fc.record({ op: fc.constant('replace' as const), at: fc.nat(), ch: fc.string({ unit: 'binary', minLength: 1, maxLength: 1 }) }),
      fc.record({ op: fc.constant('replace' as const), at: fc.nat(), ch: fc.constantFrom(...'AZaz09-_') }),
      fc.record({ op: fc.constant('insert' as const), at: fc.nat(), ch: fc.constantFrom(...'AQgw-_%=+/ ') }),
      fc.record({ op: fc.constant('delete' as const), at: fc.nat(), ch: fc.constant('') }),
    );
    fc.assert(
      fc.property(studyText, damage, (original, { op, at, ch }) => {
        const fragment = encodeStudy(original);
        const data = fragment.slice(LINK_PREFIX.length);
        const i = at % data.length;
        const damaged =
          op === 'truncate'
            ? data.slice(0, i)
            : op === 'replace'
              ? data.slice(0, i) + ch + data.slice(i + 1)
              : op === 'insert'
                ? data.slice(0, i) + ch + data.slice(i)
                : data.slice(0, i) + data.slice(i + 1);
        const result = decodeStudy(LINK_PREFIX + damaged);
        // A change in the unused low bits of the last character decodes to the same bytes:
        // then, and only then, the original study comes back.
        if (result.ok) expect(result.study).toBe(minifyJson(original));
        else expectTypedError(result);
      }),
      { numRuns: 500 },
    );
  });

  it('give a typed error for random fragments', () => {
    fc.assert(
      fc.property(fc.string({ unit: 'binary', maxLength: 200 }), (fragment) => {
        expectTypedError(decodeStudy(fragment));
        expectTypedError(decodeStudy('#' + fragment));
      }),
      { numRuns: 1000 },
    );
    fc.assert(
      fc.property(fc.stringMatching(/^[A-Za-z0-9_-]{0,300}$/), (data) => expectTypedError(decodeStudy(LINK_PREFIX + data))),
      { numRuns: 1000 },
    );
  });

  it('reject well-packed bytes that are not a study object', () => {
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 300 }), (bytes) => {
        const result = decodeStudy(encodeBytes(bytes));
        let isObject = false;
        try {
          const value: unknown = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(bytes));
          isObject = typeof value === 'object' && value !== null && !Array.isArray(value);
        } catch {
          isObject = false;
        }
        if (isObject) expect(result.ok).toBe(true);
        else expectTypedError(result);
      }),
      { numRuns: 500 },
    );
    const kind = (raw: string) => {
      const result = decodeStudy(encodeBytes(new TextEncoder().encode(raw)));
      return result.ok ? 'ok' : result.error.kind;
    };
    expect(kind('[1,2]')).toBe('not_object');
    expect(kind('42')).toBe('not_object');
    expect(kind('{"schema":1')).toBe('json');
    expect(decodeStudy(encodeBytes(new Uint8Array([0xff, 0xfe, 0x7b])))).toMatchObject({ ok: false, error: { kind: 'utf8' } });
  });

  it('name the reason: foreign, version, empty, bad character, checksum, size', () => {
    const kindOf = (fragment: string) => {
      const result = decodeStudy(fragment);
      return result.ok ? 'ok' : result.error.kind;
    };
    expect(kindOf('')).toBe('empty');
    expect(kindOf('#')).toBe('empty');
    expect(kindOf('#/about')).toBe('foreign');
    expect(kindOf('#section-2')).toBe('foreign');
    expect(kindOf('#s3.AAAA')).toBe('version');
    expect(kindOf('#s0.AAAA')).toBe('version');
    const good = encodeStudy('{"schema":1}');
    const bad = decodeStudy(good.slice(0, 5) + '*' + good.slice(6));
    expect(bad).toMatchObject({ ok: false, error: { kind: 'base64', message: expect.stringContaining('"*" at position 3') } });
    // Flip one bit of the stored CRC: the data inflates, the checksum catches it.
    const bytes = base64urlDecode(good.slice(LINK_PREFIX.length)) as Uint8Array;
    bytes[bytes.length - 1]! ^= 1;
    expect(kindOf(LINK_PREFIX + base64urlEncode(bytes))).toBe('checksum');
    // A deflate bomb: a few kB that unpack to more than the limit.
    expect(kindOf(encodeBytes(new Uint8Array(MAX_STUDY_BYTES + 1).fill(0x20)))).toBe('too_large');
  });

  it('base64url and CRC-32 match their standards', () => {
    // RFC 4648 §10 test vectors (base64url alphabet, no padding).
    const vectors: [string, string][] = [['', ''], ['f', 'Zg'], ['fo', 'Zm8'], ['foo', 'Zm9v'], ['foob', 'Zm9vYg'], ['fooba', 'Zm9vYmE'], ['foobar', 'Zm9vYmFy']];
    for (const [plain, coded] of vectors) {
      expect(base64urlEncode(new TextEncoder().encode(plain))).toBe(coded);
      expect(new TextDecoder().decode(base64urlDecode(coded) as Uint8Array)).toBe(plain);
    }
    expect(base64urlEncode(new Uint8Array([0xfb, 0xff]))).toBe('-_8');
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 100 }), (bytes) => {
        expect(base64urlDecode(base64urlEncode(bytes))).toEqual(bytes);
      }),
    );
    // The CRC-32 check value of "123456789" (IEEE 802.3 / zlib).
    expect(crc32(new TextEncoder().encode('123456789'))).toBe(0xcbf43926);
  });
});
