// Links that used to hang or break the page, opened in the built page: a link with 20 000 bodies
// (valid for the solver, far beyond what the page can draw), a link whose irregularities are a
// measured file (the browser cannot read it; the page used to stop at "Failed to start"), and a
// 1 GiB deflate bomb in a 1.4 MB link. Each shows its reason, naming the field where there is
// one, and the default study, within OPEN_WITHIN_MS of the page's load event, and the main thread
// answers throughout (no gap over MAX_GAP_MS between two probes).

import { readFileSync } from 'node:fs';
import zlib from 'node:zlib';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { beforeAll, describe, expect, it } from 'vitest';
import initWasm, { default_study } from '../../worker/pkg/railopt.js';
import { base64urlEncode, crc32, encodeStudy } from '../../web/share';
import { useBrowser } from './harness';

const ROOT = path.resolve(import.meta.dirname, '../..');
const browser = useBrowser();
/** From the load event to the message and the default study on screen. */
const OPEN_WITHIN_MS = 2_500;
/** Longest the main thread may be unresponsive to a probe. */
const MAX_GAP_MS = 1_000;

type Study = { name: string; vehicle: { bodies: { name: string; role: string }[] }; track: { irregularities: unknown } };
let study: Study;

beforeAll(async () => {
  await initWasm({ module_or_path: readFileSync(path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm')) });
  study = JSON.parse(default_study()) as Study;
});

interface Outcome {
  page: Page;
  problems: string[];
  /** Load event → message and a study on screen, ms. */
  openedMs: number;
  /** Longest wait for the main thread to answer a probe, ms. */
  gapMs: number;
  message: string;
  status: string;
}

/** Opens `fragment` in a new page, probing the main thread every 100 ms until a study is on screen. */
async function openTimed(fragment: string): Promise<Outcome> {
  const { page, problems } = await browser.open();
  await page.goto('about:blank');
  await page.goto(browser.base() + '#' + fragment, { waitUntil: 'load' });
  const loaded = Date.now();
  let gapMs = 0;
  for (;;) {
    const asked = Date.now();
    const state = await page.evaluate(() => ({
      ready: document.body.dataset.state === 'ready' && Number(document.body.dataset.shown ?? '0') > 0,
      failed: document.body.dataset.state === 'failed',
      message: document.getElementById('message')!.hidden ? '' : (document.getElementById('message')!.textContent ?? ''),
      status: document.getElementById('status')!.textContent ?? '',
    }));
    gapMs = Math.max(gapMs, Date.now() - asked);
    if (state.ready || state.failed || Date.now() - loaded > 60_000) {
      return { page, problems, openedMs: Date.now() - loaded, gapMs, message: state.message, status: state.status };
    }
    await new Promise((resolve) => setTimeout(resolve, 100));
  }
}

function expectDefaultStudyWithin(outcome: Outcome): void {
  expect(outcome.status.startsWith(`${study.name}:`), outcome.status).toBe(true);
  expect(outcome.message).toContain('The default study is shown instead.');
  expect(outcome.openedMs, 'load → default study shown, ms').toBeLessThan(OPEN_WITHIN_MS);
  expect(outcome.gapMs, 'longest main-thread gap, ms').toBeLessThan(MAX_GAP_MS);
  expect(outcome.problems).toEqual([]);
}

describe('links that used to hang or break the page', () => {
  it('a link with 20 000 bodies shows the body limit and the default study, the page answering throughout', async () => {
    const big = structuredClone(study);
    const frame = big.vehicle.bodies.find((b) => b.role === 'bogie_frame')!;
    for (let i = 0; i < 20_000; i += 1) big.vehicle.bodies.push({ ...frame, name: `extra_${i}` });
    const outcome = await openTimed(encodeStudy(JSON.stringify(big)));
    console.log(`20 000 bodies: shown after ${outcome.openedMs} ms, longest gap ${outcome.gapMs} ms`);
    expect(outcome.message).toContain('vehicle.bodies');
    expect(outcome.message).toContain('20007 bodies: this page shows studies of at most 64 bodies');
    expectDefaultStudyWithin(outcome);
    await outcome.page.close();
  });

  it('a link with measured irregularities says only the CLI reads the file, and shows the default study', async () => {
    const measured = structuredClone(study);
    measured.track.irregularities = { kind: 'measured', file: 'track.csv', blend_length: 10 };
    const outcome = await openTimed(encodeStudy(JSON.stringify(measured)));
    expect(outcome.status).not.toBe('Failed to start');
    expect(outcome.message).toContain('this study needs a measured irregularity file, which only the CLI can read');
    expect(outcome.message).toContain('track.irregularities.kind');
    expectDefaultStudyWithin(outcome);
    await outcome.page.close();
  });

  it('a 1 GiB deflate bomb in a 1.4 MB link is refused as too large at once', async () => {
    const block = zlib.deflateRawSync(Buffer.alloc(1 << 20), { level: 9, finishFlush: zlib.constants.Z_FULL_FLUSH });
    const packed = Buffer.concat([...Array.from({ length: 1024 }, () => block), zlib.deflateRawSync(Buffer.alloc(0))]);
    const out = new Uint8Array(packed.length + 4);
    out.set(packed);
    new DataView(out.buffer).setUint32(packed.length, crc32(new Uint8Array(0)));
    const fragment = 's1.' + base64urlEncode(out);
    // The same length of junk: what a 1.4 MB URL costs by itself (Chromium and the test's DevTools
    // connection carry the URL in many messages: ~0.9 s of native main-thread time measured,
    // no JavaScript), against which the bomb's decoding must add nothing noticeable.
    const junk = await openTimed('s1.' + 'A'.repeat(fragment.length - 3));
    await junk.page.close();
    const outcome = await openTimed(fragment);
    console.log(`1 GiB bomb: shown after ${outcome.openedMs} ms, longest gap ${outcome.gapMs} ms; junk of its length ${junk.openedMs} ms, gap ${junk.gapMs} ms`);
    expect(outcome.message).toMatch(/the study in the link is larger than 4 MiB once unpacked/);
    expect(outcome.status.startsWith(`${study.name}:`), outcome.status).toBe(true);
    expect(outcome.message).toContain('The default study is shown instead.');
    expect(outcome.openedMs, 'load → default study shown, ms').toBeLessThan(Math.max(OPEN_WITHIN_MS, junk.openedMs + 500));
    expect(outcome.gapMs, 'longest main-thread gap, ms').toBeLessThan(Math.max(MAX_GAP_MS, junk.gapMs + 300));
    expect(outcome.problems).toEqual([]);
    await outcome.page.close();
  });
});
