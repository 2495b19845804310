// Study links: the URL fragment holds the whole study, versioned and compressed.
//
//   #s1.<payload>
//   payload = base64url, no padding, of  deflate-raw(utf8(study)) ‖ crc32(utf8(study))
//
// "s1" is the link format version (not the study schema, which the study carries itself).
// The study text is minified first (whitespace outside strings removed, every token kept as
// written), so decoding gives back the same study exactly, including numbers JavaScript could
// not represent. The CRC-32 (big-endian, 4 bytes) catches links that were truncated or altered
// yet still inflate to something. Decoding never throws: every failure is a ShareError value
// with a message a user can act on.

import { Inflate, deflateSync } from 'fflate';
import { minifyJson } from './json-text';

export const LINK_VERSION = 1;
export const LINK_PREFIX = `s${LINK_VERSION}.`;
/** Largest study accepted from a link, after decompression (a guard against deflate bombs). */
export const MAX_STUDY_BYTES = 4 * 1024 * 1024;
/** Largest fragment read at all (browsers accept about 2 MB URLs). */
export const MAX_FRAGMENT_CHARS = 2 * 1024 * 1024;

export type ShareErrorKind =
  | 'empty'
  | 'foreign'
  | 'version'
  | 'too_large'
  | 'base64'
  | 'compression'
  | 'checksum'
  | 'utf8'
  | 'json'
  | 'not_object'
  | 'unreadable';

export interface ShareError {
  kind: ShareErrorKind;
  message: string;
}

export type DecodeResult = { ok: true; study: string } | { ok: false; error: ShareError };

const BASE64URL = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
const BASE64URL_VALUE = new Map([...BASE64URL].map((ch, i) => [ch, i] as const));

export function base64urlEncode(bytes: Uint8Array): string {
  let out = '';
  for (let i = 0; i < bytes.length; i += 3) {
    const b0 = bytes[i]!;
    const b1 = bytes[i + 1];
    const b2 = bytes[i + 2];
    out += BASE64URL[b0 >> 2]!;
    out += BASE64URL[((b0 & 3) << 4) | ((b1 ?? 0) >> 4)]!;
    if (b1 !== undefined) out += BASE64URL[((b1 & 15) << 2) | ((b2 ?? 0) >> 6)]!;
    if (b2 !== undefined) out += BASE64URL[b2 & 63]!;
  }
  return out;
}

/** Strict base64url (no padding) decoder; returns a ShareError naming the first bad character. */
export function base64urlDecode(text: string): Uint8Array | ShareError {
  if (text.length % 4 === 1) {
    return { kind: 'base64', message: `the link is damaged: its data has an impossible length (${text.length} characters)` };
  }
  const bytes = new Uint8Array(Math.floor((text.length * 3) / 4));
  let bits = 0;
  let buffer = 0;
  let n = 0;
  for (let i = 0; i < text.length; i += 1) {
    const value = BASE64URL_VALUE.get(text[i]!);
    if (value === undefined) {
      const shown = JSON.stringify(text[i]);
      return { kind: 'base64', message: `the link is damaged: character ${shown} at position ${i + 1} of its data is not allowed` };
    }
    buffer = (buffer << 6) | value;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes[n] = (buffer >> bits) & 0xff;
      n += 1;
    }
  }
  return bytes.subarray(0, n);
}

const CRC_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let i = 0; i < 256; i += 1) {
    let c = i;
    for (let k = 0; k < 8; k += 1) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    table[i] = c >>> 0;
  }
  return table;
})();

/** CRC-32 (IEEE 802.3, as in zip and PNG). */
export function crc32(bytes: Uint8Array): number {
  let c = 0xffffffff;
  for (const byte of bytes) c = CRC_TABLE[(c ^ byte) & 0xff]! ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

/** Packs raw bytes as a link fragment (without '#'). Exposed for tests of the decoder. */
export function encodeBytes(raw: Uint8Array): string {
  const packed = deflateSync(raw, { level: 9 });
  const out = new Uint8Array(packed.length + 4);
  out.set(packed);
  new DataView(out.buffer).setUint32(packed.length, crc32(raw));
  return LINK_PREFIX + base64urlEncode(out);
}

/** The fragment (without '#') that carries `studyText`, a JSON document. */
export function encodeStudy(studyText: string): string {
  return encodeBytes(new TextEncoder().encode(minifyJson(studyText)));
}

function inflateLimited(packed: Uint8Array): Uint8Array | ShareError {
  const chunks: Uint8Array[] = [];
  let size = 0;
  let tooLarge = false;
  try {
    const inflater = new Inflate((chunk) => {
      size += chunk.length;
      if (size > MAX_STUDY_BYTES) {
        tooLarge = true;
        throw new Error('too large');
      }
      chunks.push(chunk);
    });
    inflater.push(packed, true);
  } catch (error) {
    if (tooLarge) {
      return { kind: 'too_large', message: `the study in the link is larger than ${MAX_STUDY_BYTES / 1024 / 1024} MiB` };
    }
    const why = error instanceof Error ? error.message : String(error);
    return { kind: 'compression', message: `the link is damaged: its compressed data cannot be unpacked (${why})` };
  }
  const raw = new Uint8Array(size);
  let offset = 0;
  for (const chunk of chunks) {
    raw.set(chunk, offset);
    offset += chunk.length;
  }
  return raw;
}

function isError(value: unknown): value is ShareError {
  return typeof value === 'object' && value !== null && 'kind' in value && 'message' in value;
}

function failure(error: ShareError): DecodeResult {
  return { ok: false, error };
}

function decodeUnchecked(fragmentIn: string): DecodeResult {
  const fragment = fragmentIn.startsWith('#') ? fragmentIn.slice(1) : fragmentIn;
  if (fragment.length === 0) return failure({ kind: 'empty', message: 'the link holds no study' });
  if (fragment.length > MAX_FRAGMENT_CHARS) {
    return failure({ kind: 'too_large', message: `the link is longer than ${MAX_FRAGMENT_CHARS} characters` });
  }
  const version = /^s(\d{1,6})\./.exec(fragment);
  if (!version) {
    return failure({
      kind: 'foreign',
      message: `the link's #fragment is not a railopt study (a study link starts with #${LINK_PREFIX})`,
    });
  }
  if (Number(version[1]) !== LINK_VERSION) {
    return failure({
      kind: 'version',
      message: `the link is in format version ${version[1]}, this page reads version ${LINK_VERSION}`,
    });
  }
  const bytes = base64urlDecode(fragment.slice(version[0].length));
  if (isError(bytes)) return failure(bytes);
  if (bytes.length < 5) return failure({ kind: 'compression', message: 'the link is damaged: its data is too short' });
  const packed = bytes.subarray(0, bytes.length - 4);
  const expected = new DataView(bytes.buffer, bytes.byteOffset + packed.length, 4).getUint32(0);
  const raw = inflateLimited(packed);
  if (isError(raw)) return failure(raw);
  if (crc32(raw) !== expected) {
    return failure({ kind: 'checksum', message: 'the link is damaged: its checksum does not match (truncated or altered)' });
  }
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true }).decode(raw);
  } catch {
    return failure({ kind: 'utf8', message: 'the study in the link is not UTF-8 text' });
  }
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch (error) {
    const why = error instanceof Error ? error.message : String(error);
    return failure({ kind: 'json', message: `the study in the link is not valid JSON (${why})` });
  }
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    return failure({ kind: 'not_object', message: 'the link holds JSON, but not a study object' });
  }
  return { ok: true, study: text };
}

/**
 * Reads a study from a fragment (with or without its leading '#'). Never throws.
 * On success, `study` is the minified study text exactly as it was encoded.
 */
export function decodeStudy(fragment: string): DecodeResult {
  try {
    return decodeUnchecked(fragment);
  } catch (error) {
    // Defensive: nothing above is expected to throw, but a link must never break the page.
    const why = error instanceof Error ? error.message : String(error);
    return failure({ kind: 'unreadable', message: `the link cannot be read (${why})` });
  }
}
