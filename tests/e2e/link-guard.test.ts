// Links that used to hang or break the page, opened in the built page: a link with 20 000 bodies
// (valid for the solver, far beyond what the page can draw), a link whose irregularities are a
// measured file (the browser cannot read it; the page used to stop at "Failed to start"), and a
// 1 GiB deflate bomb in a 1.4 MB link, and a results link with 40 000 evaluations (the study is
// shown without them). Each shows its reason, naming the field where there is
// one, and the default study, within OPEN_WITHIN_MS of the page's load event, and the main thread
// answers throughout (no task of the main thread over MAX_GAP_MS).

import { readFileSync } from 'node:fs';
import zlib from 'node:zlib';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { beforeAll, describe, expect, it } from 'vitest';
import initWasm, { default_study, study_design } from '../../worker/pkg/railopt.js';
import { base64urlEncode, crc32, encodeShare, encodeStudy } from '../../web/share';
import type { StudyRecord } from '../../web/records';
import type { StudyDesign } from '../../worker/protocol';
import { LINK_OPEN_TIMEOUT_MS } from '../../web/link-open';
import { useBrowser } from './harness';

const ROOT = path.resolve(import.meta.dirname, '../..');
const browser = useBrowser();
/** From the load event to the message and the default study on screen. */
const OPEN_WITHIN_MS = 2_500;
/**
 * The same for a link of more than a megabyte: such a URL alone costs Chromium 1.5–3.5 s here
 * (junk of the same length, measured in the tests below, on a loaded 2-core machine), and the
 * link's worker is stopped after LINK_OPEN_TIMEOUT_MS in any case.
 */
const LONG_URL_OPEN_WITHIN_MS = LINK_OPEN_TIMEOUT_MS + 2_000;
/** Longest task the page's main thread may run. */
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
  /** Load event → message and a study on screen, ms (the page's own clock). */
  openedMs: number;
  /** Longest task of the page's main thread from navigation to then (Long Tasks API), ms. */
  gapMs: number;
  message: string;
  status: string;
}

/**
 * Opens `fragment` in a new page and waits until a study is on screen; the timings come from the
 * page itself (navigation timing, a MutationObserver on body[data-shown], the Long Tasks API), so
 * they do not include the test's DevTools round trips.
 */
async function openTimed(fragment: string): Promise<Outcome> {
  const { page, problems } = await browser.open();
  await page.goto('about:blank');
  await page.addInitScript(() => {
    const probe = { longest: 0, shownAt: 0 };
    (window as unknown as { __probe: typeof probe }).__probe = probe;
    new PerformanceObserver((list) => {
      for (const entry of list.getEntries()) probe.longest = Math.max(probe.longest, entry.duration);
    }).observe({ type: 'longtask', buffered: true });
    document.addEventListener('DOMContentLoaded', () =>
      new MutationObserver(() => {
        if (!probe.shownAt && Number(document.body.dataset.shown ?? '0') > 0) probe.shownAt = performance.now();
      }).observe(document.body, { attributes: true }),
    );
  });
  await page.goto(browser.base() + '#' + fragment, { waitUntil: 'load' });
  await page.waitForFunction(
    () => (document.body.dataset.state === 'ready' && Number(document.body.dataset.shown ?? '0') > 0) || document.body.dataset.state === 'failed',
    undefined,
    { timeout: 90_000, polling: 100 },
  );
  const seen = await page.evaluate(() => {
    const probe = (window as unknown as { __probe: { longest: number; shownAt: number } }).__probe;
    const navigation = performance.getEntriesByType('navigation')[0] as PerformanceNavigationTiming;
    return {
      openedMs: Math.round((probe.shownAt || performance.now()) - navigation.loadEventEnd),
      gapMs: Math.round(probe.longest),
      message: document.getElementById('message')!.hidden ? '' : (document.getElementById('message')!.textContent ?? ''),
      status: document.getElementById('status')!.textContent ?? '',
    };
  });
  return { page, problems, ...seen };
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
    expect(outcome.openedMs, 'load → default study shown, ms').toBeLessThan(LONG_URL_OPEN_WITHIN_MS);
    expect(outcome.gapMs, 'longest main-thread gap, ms').toBeLessThan(Math.max(MAX_GAP_MS, junk.gapMs + 300));
    expect(outcome.problems).toEqual([]);
    await outcome.page.close();
  });

  it('a results link with 40 000 evaluations shows the study without them, saying why', async () => {
    const named = JSON.stringify({ ...study, name: 'e2e: many evaluations' });
    const design = study_design(named) as StudyDesign;
    const evaluations = Array.from({ length: 40_000 }, (_, id) => ({
      id, role: 'glods' as const, x: design.original_x.map((v) => v * (1 + Math.sin(id) / 3)), f: Math.cos(id * 1.7) + 2, dp: Math.sin(id) + 1,
      nca: 1.1, speed: 40, penalty: 0, derailed: false, derailment_reason: null, failed: null, cv_table: null, wall_ms: 1, steps: 1,
    }));
    const record: StudyRecord = {
      key: 'k', name: 'e2e: many evaluations', study: named, design, weights: null, glods_state: null, evaluations,
      status: 'finished', finish_message: null, workers: 1, created: 0, updated: 0, budget: 40_000,
    };
    const encoded = encodeShare(named, record, 2_000_000);
    expect(encoded.evaluations).toBe(40_000);
    // A URL this long costs time by itself: compared with junk of its length, as for the bomb.
    const junk = await openTimed('s1.' + 'A'.repeat(encoded.fragment.length - 3));
    await junk.page.close();
    const outcome = await openTimed(encoded.fragment);
    console.log(`40 000 evaluations (${encoded.fragment.length} characters): shown after ${outcome.openedMs} ms, longest gap ${outcome.gapMs} ms; junk of its length ${junk.openedMs} ms, gap ${junk.gapMs} ms`);
    expect(outcome.status.startsWith('e2e: many evaluations:'), outcome.status).toBe(true);
    expect(outcome.message).toContain('The evaluations in this link cannot be shown: the link holds 40000 evaluations, this page takes at most 2000 from a link. The study is shown without them.');
    expect(outcome.openedMs, 'load → study shown, ms').toBeLessThan(LONG_URL_OPEN_WITHIN_MS);
    expect(outcome.gapMs, 'longest main-thread gap, ms').toBeLessThan(Math.max(MAX_GAP_MS, junk.gapMs + 300));
    expect(outcome.problems).toEqual([]);
    await outcome.page.close();
  });
});
