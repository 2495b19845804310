// Whitespace-only JSON rewriting (web/json-text.ts): tokens survive, layout matches JSON.stringify.

import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { minifyJson, prettyJson } from '../../web/json-text';

describe('json text', () => {
  it('minify equals JSON.stringify without indentation, for any JSON value', () => {
    fc.assert(
      fc.property(fc.jsonValue(), (value) => {
        expect(minifyJson(JSON.stringify(value, null, 2))).toBe(JSON.stringify(value));
      }),
      { numRuns: 500 },
    );
  });

  it('pretty equals JSON.stringify(value, null, 2), for any JSON value and any spacing', () => {
    fc.assert(
      fc.property(fc.jsonValue(), fc.constantFrom(0, 1, 4, '\t'), (value, space) => {
        expect(prettyJson(JSON.stringify(value, null, space))).toBe(JSON.stringify(value, null, 2));
      }),
      { numRuns: 500 },
    );
  });

  it('keeps whitespace and escapes inside strings', () => {
    const text = '{ "a b" : "x \\" {[ ,:\\\\" , "n" : [ 1.50 , -0 , 1e400 ] }';
    expect(minifyJson(text)).toBe('{"a b":"x \\" {[ ,:\\\\","n":[1.50,-0,1e400]}');
    expect(prettyJson(text)).toBe('{\n  "a b": "x \\" {[ ,:\\\\",\n  "n": [\n    1.50,\n    -0,\n    1e400\n  ]\n}');
  });
});
