// The link decoder's bounds (web/share.ts): a deflate bomb is stopped as soon as its output passes
// the study limit (not after inflating all of it), and a fragment longer than the limit is refused
// before anything is decoded.

import zlib from 'node:zlib';
import { describe, expect, it } from 'vitest';
import {
  MAX_FRAGMENT_CHARS,
  MAX_STUDY_BYTES,
  base64urlEncode,
  crc32,
  decodeShare,
  encodeStudy,
  inflateLimited,
} from '../../web/share';

/** A raw-deflate stream of `mib` MiB of zeros (~1 kB per MiB), built from one flushed block. */
export function deflateBomb(mib: number): Uint8Array {
  const block = zlib.deflateRawSync(Buffer.alloc(1 << 20), { level: 9, finishFlush: zlib.constants.Z_FULL_FLUSH });
  const end = zlib.deflateRawSync(Buffer.alloc(0));
  const out = new Uint8Array(block.length * mib + end.length);
  for (let i = 0; i < mib; i += 1) out.set(block, i * block.length);
  out.set(end, block.length * mib);
  return out;
}

/** A link fragment of format `version` whose payload is `packed` (any CRC: it is checked last). */
export function fragmentOf(packed: Uint8Array, version = 1): string {
  const out = new Uint8Array(packed.length + 4);
  out.set(packed);
  new DataView(out.buffer).setUint32(packed.length, crc32(new Uint8Array(0)));
  return `s${version}.` + base64urlEncode(out);
}

describe('the link decoder stops a deflate bomb at the limit', () => {
  it('a 1 GiB deflate bomb in a 1.4 MB link is refused as too large within a second', () => {
    const fragment = fragmentOf(deflateBomb(1024));
    expect(fragment.length).toBeLessThan(MAX_FRAGMENT_CHARS);
    const started = performance.now();
    const decoded = decodeShare(fragment);
    const ms = performance.now() - started;
    expect(decoded.ok).toBe(false);
    if (!decoded.ok) {
      expect(decoded.error.kind).toBe('too_large');
      expect(decoded.error.message).toMatch(/larger than 4 MiB/);
    }
    expect(ms, 'decode time, ms').toBeLessThan(1000);
  });

  it('inflation stops after the limit plus one step of output, whatever the payload', () => {
    // 1 GiB behind a 1 MiB limit: the work is that of ~2 MiB (milliseconds), not of 1 GiB (seconds).
    const bomb = deflateBomb(1024);
    const started = performance.now();
    expect(inflateLimited(bomb, 1 << 20)).toMatchObject({ kind: 'too_large' });
    expect(performance.now() - started, 'ms').toBeLessThan(250);
  });

  it('a payload just under the limit still inflates, byte for byte', () => {
    const text = '[' + '0,'.repeat((MAX_STUDY_BYTES - 100) / 2) + '0]';
    const packed = zlib.deflateRawSync(Buffer.from(text));
    const raw = inflateLimited(packed);
    expect(raw).toBeInstanceOf(Uint8Array);
    expect(Buffer.from(raw as Uint8Array).toString()).toBe(text);
  });

  it('a truncated stream is refused as damaged, not read as a shorter study', () => {
    const packed = zlib.deflateRawSync(Buffer.from(JSON.stringify({ schema: 1, name: 'x'.repeat(5000) })));
    const cut = inflateLimited(packed.subarray(0, packed.length - 3));
    expect(cut).toMatchObject({ kind: 'compression' });
  });

  it('a fragment over the length limit is refused before decoding', () => {
    const fragment = encodeStudy('{"schema":1}') + 'A'.repeat(MAX_FRAGMENT_CHARS);
    const started = performance.now();
    const decoded = decodeShare(fragment);
    expect(performance.now() - started).toBeLessThan(100);
    expect(decoded).toMatchObject({ ok: false, error: { kind: 'too_large' } });
  });
});
