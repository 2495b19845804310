// End-to-end test of the preliminary studies' views (web/studies.ts) on the built page (dist/)
// in headless Chromium: a scenario screening of T1 and T4 on one track section runs its cases in
// the page's worker pool, fills the four bar plots (canvas ink probe) and the 16-row table, and
// exports the table as CSV and a plot as PNG; a long sensitivity run is cancelled, and the pool
// runs the next study afterwards; no console or worker errors on the way.

import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { SHOTS, ink, useBrowser } from './harness';

const { open } = useBrowser({ acceptDownloads: true });

const SCREENING = '#studies-screening';

describe('the preliminary studies', () => {
  it('runs a short screening in the workers, draws and tabulates it, exports it, and cancels a long run', async () => {
    const { page, problems } = await open();
    expect(await page.getAttribute('body', 'data-state')).toBe('ready');
    // One section of each scenario (the default study has 8), T1 and T4 only.
    await page.fill(`${SCREENING} .studies-field input`, '1');
    for (const name of ['T2', 'T3', 'T5', 'T6']) await page.uncheck(`${SCREENING} input[value="${name}"]`);
    await page.waitForFunction(
      (selector) => /^2 runs, 0\.50 km/.test(document.querySelector(`${selector} .studies-estimate`)?.textContent ?? ''),
      SCREENING,
      { timeout: 10_000 },
    );
    await page.click(`${SCREENING} .studies-run`);
    await page.waitForSelector(`${SCREENING}[data-run="done"]`, { timeout: 40_000 });

    expect(await page.textContent(`${SCREENING} .studies-count`)).toMatch(/^2 \/ 2 cases done/);
    const plots = await page.$$(`${SCREENING} .studies-plot`);
    expect(plots).toHaveLength(4);
    for (const index of [1, 2, 3, 4]) {
      const { width, inked, colours } = await ink(page, `${SCREENING} .studies-plot:nth-child(${index})`);
      expect(width, `plot ${index} width`).toBeGreaterThan(200);
      // Bars of two scenarios, the limit line and the axes: far beyond an empty frame.
      expect(inked, `plot ${index}: inked pixels`).toBeGreaterThan(2000);
      expect(colours, `plot ${index}: distinct colours`).toBeGreaterThan(3);
    }
    const rows = await page.$$eval(`${SCREENING} .studies-table tbody tr`, (trs) => trs.map((tr) => tr.textContent ?? ''));
    expect(rows).toHaveLength(16);
    const header = await page.$$eval(`${SCREENING} .studies-table thead th`, (ths) => ths.map((th) => th.textContent));
    expect(header).toEqual(['i', 'CV', 'group', 'T1 tangent %', 'T1 curve %', 'T4 tangent %', 'T4 curve %']);
    const notes = (await page.textContent(`${SCREENING} .studies-notes`)) ?? '';
    expect(notes).toMatch(/T1: .*V = \d+\.\d\d m\/s/);

    const [csv] = await Promise.all([page.waitForEvent('download'), page.click(`${SCREENING} [data-export="csv"]`)]);
    const csvText = readFileSync(await csv.path(), 'utf8');
    expect(csvText.split('\n')[0]).toBe('i,CV,group,T1 tangent %,T1 curve %,T4 tangent %,T4 curve %');
    expect(csvText.trim().split('\n')).toHaveLength(17);
    const [png] = await Promise.all([page.waitForEvent('download'), page.click(`${SCREENING} [data-export="png"]`)]);
    const pngBytes = readFileSync(await png.path());
    expect(pngBytes.subarray(1, 4).toString('latin1')).toBe('PNG');
    expect(pngBytes.length).toBeGreaterThan(2000);
    await page.locator('#studies').screenshot({ path: path.join(SHOTS, 'studies-screening.png') });

    // The sensitivity: 53 runs, far too long for a test; cancel it once a case is in flight.
    await page.click('[data-tab="sensitivity"]');
    await page.fill('#studies-sensitivity .studies-field input', '1');
    await page.fill('#studies-sensitivity .studies-field.wide input >> nth=1', '');
    await page.click('#studies-sensitivity .studies-run');
    await page.waitForSelector('#studies-sensitivity[data-run="running"] .studies-workers li.mine', { timeout: 10_000 });
    await page.click('#studies-sensitivity .studies-cancel');
    await page.waitForSelector('#studies-sensitivity[data-run="cancelled"]', { timeout: 10_000 });
    expect(await page.textContent('#studies-sensitivity .studies-count')).toMatch(/cancelled/);

    // The pool's replaced workers run the next study.
    await page.click('[data-tab="screening"]');
    for (const name of ['T4']) await page.uncheck(`${SCREENING} input[value="${name}"]`);
    await page.click(`${SCREENING} .studies-run`);
    await page.waitForSelector(`${SCREENING}[data-run="done"]`, { timeout: 30_000 });
    expect(await page.textContent(`${SCREENING} .studies-count`)).toMatch(/^1 \/ 1 cases done/);

    expect(problems).toEqual([]);
    await page.close();
  }, 90_000);

  it('runs a track length of two sections and a sensitivity of the NCA alone, and draws both', async () => {
    const { page, problems } = await open();
    await page.click('[data-tab="track_length"]');
    const TRACK = '#studies-track_length';
    await page.fill(`${TRACK} .studies-field input >> nth=0`, '2');
    await page.waitForFunction((selector) => /^1 run, 0\.50 km/.test(document.querySelector(`${selector} .studies-estimate`)?.textContent ?? ''), TRACK, { timeout: 10_000 });
    await page.click(`${TRACK} .studies-run`);
    await page.waitForSelector(`${TRACK}[data-run="done"]`, { timeout: 30_000 });
    expect(await page.$$(`${TRACK} .studies-plot`)).toHaveLength(4);
    for (const index of [1, 2, 3, 4]) {
      const { inked, colours } = await ink(page, `${TRACK} .studies-plot:nth-child(${index})`);
      expect(inked, `track-length plot ${index}: inked pixels`).toBeGreaterThan(2000);
      expect(colours, `track-length plot ${index}: distinct colours`).toBeGreaterThan(3);
    }
    // 16 quantities × 2 zones, CVs after n = 1 and 2 sections.
    expect(await page.$$(`${TRACK} .studies-table tbody tr`)).toHaveLength(32);
    const header = await page.$$eval(`${TRACK} .studies-table thead th`, (ths) => ths.map((th) => th.textContent));
    expect(header.slice(-2)).toEqual(['n=1', 'n=2']);
    await page.locator('#studies').screenshot({ path: path.join(SHOTS, 'studies-track-length.png') });

    const SENS = '#studies-sensitivity';
    await page.click('[data-tab="sensitivity"]');
    await page.fill(`${SENS} .studies-field input >> nth=0`, '1');
    await page.fill(`${SENS} .studies-field.wide input >> nth=1`, '13');
    // NCA at the five values of x (its x = 0.5 is the original design): 5 runs.
    await page.waitForFunction((selector) => /^5 runs/.test(document.querySelector(`${selector} .studies-estimate`)?.textContent ?? ''), SENS, { timeout: 10_000 });
    await page.click(`${SENS} .studies-run`);
    await page.waitForSelector(`${SENS}[data-run="done"]`, { timeout: 45_000 });
    for (const index of [1, 2]) {
      const { inked } = await ink(page, `${SENS} .studies-plot:nth-child(${index})`);
      expect(inked, `sensitivity plot ${index}: inked pixels`).toBeGreaterThan(1000);
    }
    const row = await page.$$eval(`${SENS} .studies-table tbody tr`, (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)));
    expect(row).toHaveLength(1);
    expect(row[0]![1]).toBe('nca');
    expect(row[0]!.at(-1)).toBe('1');
    await page.locator('#studies').screenshot({ path: path.join(SHOTS, 'studies-sensitivity.png') });
    expect(problems).toEqual([]);
    await page.close();
  }, 90_000);
});
