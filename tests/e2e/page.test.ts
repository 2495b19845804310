// End-to-end tests of the built page (dist/) in headless Debian Chromium: the page loads with no
// console or worker errors, both plots are drawn, a shared URL restores the study exactly, and
// damaged, foreign or invalid links show a clear message while the default study stays.
// Screenshots (laptop and phone widths) go to test-results/.

import { readFileSync } from 'node:fs';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { beforeAll, describe, expect, it } from 'vitest';
import { prettyJson } from '../../web/json-text';
import { LINK_PREFIX, encodeStudy } from '../../web/share';
import { SHOTS, ink, useBrowser } from './harness';

const { open } = useBrowser({ acceptDownloads: true });

async function message(page: Page): Promise<string | null> {
  return page.evaluate(() => {
    const box = document.getElementById('message');
    return box && !box.hidden ? (box.textContent ?? '') : null;
  });
}

/** The study as the Export button saves it. */
async function exported(page: Page): Promise<string> {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export')]);
  return readFileSync(await download.path(), 'utf8');
}

/** The default study, as the page exports it. */
let defaultStudy = '';

beforeAll(async () => {
  const { page } = await open();
  defaultStudy = await exported(page);
  await page.close();
});

describe('the page', () => {
  it('loads the default study with no console or worker errors and draws both plots', async () => {
    const { page, problems } = await open();
    expect(await page.getAttribute('body', 'data-state')).toBe('ready');
    expect(await message(page)).toBeNull();
    const summary = (await page.textContent('#summary')) ?? '';
    expect(summary).toMatch(/Vehicle: \d+ bodies, \d+ spring-dampers/);
    expect(summary).toMatch(/Track: \d+ sections/);
    expect(summary).toContain('Design variables');
    for (const plot of ['#plot-geometry', '#plot-irregularities']) {
      const { width, inked, colours } = await ink(page, plot);
      expect(width, `${plot} canvas width`).toBeGreaterThan(200);
      // Curves, shading and axes: well beyond an empty frame.
      expect(inked, `${plot}: inked pixels`).toBeGreaterThan(2000);
      expect(colours, `${plot}: distinct colours`).toBeGreaterThan(3);
    }
    expect(JSON.parse(defaultStudy)).toMatchObject({ schema: 1 });
    await page.screenshot({ path: path.join(SHOTS, 'page-laptop.png'), fullPage: true });
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(300);
    await page.screenshot({ path: path.join(SHOTS, 'page-phone.png'), fullPage: true });
    expect(problems).toEqual([]);
    await page.close();
  });

  it('restores a shared study exactly from the URL', async () => {
    const study = JSON.parse(defaultStudy) as { name: string; run: { nca: number } };
    study.name = 'Shared from a link — ü, "quotes"';
    study.run.nca = 0.625;
    const original = JSON.stringify(study, null, 2);
    const { page, problems } = await open('#' + encodeStudy(original));
    expect(await message(page)).toBeNull();
    expect(await page.textContent('#summary')).toContain('Shared from a link — ü, "quotes"');
    expect(await exported(page)).toBe(prettyJson(original) + '\n');
    expect(problems).toEqual([]);
    await page.close();
  });

  it('writes the shown study into the URL with Share, and the link reopens it', async () => {
    const { page, problems } = await open();
    const before = Number(await page.getAttribute('body', 'data-shown'));
    await page.selectOption('#scenario', 'T4');
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, before);
    const chosen = await exported(page);
    expect(JSON.parse(chosen)).toMatchObject({ track: { irregularities: { kind: 'synthetic' } } });
    const { inked } = await ink(page, '#plot-irregularities');
    expect(inked, 'irregularity plot of T4: inked pixels').toBeGreaterThan(2000);
    await page.screenshot({ path: path.join(SHOTS, 'page-T4-laptop.png'), fullPage: true });
    await page.click('#share');
    const url = page.url();
    expect(new URL(url).hash.startsWith('#' + LINK_PREFIX)).toBe(true);
    const reopened = await open(new URL(url).hash);
    expect(await exported(reopened.page)).toBe(chosen);
    expect([...problems, ...reopened.problems]).toEqual([]);
    await page.close();
    await reopened.page.close();
  });

  it('shows a clear message for a damaged link and keeps the default study', async () => {
    const fragment = encodeStudy(defaultStudy);
    const middle = LINK_PREFIX.length + Math.floor((fragment.length - LINK_PREFIX.length) / 2);
    const damaged = fragment.slice(0, middle) + (fragment[middle] === 'A' ? 'B' : 'A') + fragment.slice(middle + 1);
    for (const [hash, expected] of [
      ['#' + damaged, /This study link cannot be opened: the link is damaged/],
      ['#' + fragment.slice(0, fragment.length - 40), /This study link cannot be opened: the link is damaged/],
      ['#hello-world', /not a railopt study/],
    ] as const) {
      const { page, problems } = await open(hash);
      expect(await page.getAttribute('body', 'data-state')).toBe('ready');
      expect(await message(page)).toMatch(expected);
      expect(await message(page)).toContain('The default study is shown instead.');
      expect(await exported(page)).toBe(defaultStudy);
      expect(problems).toEqual([]);
      await page.close();
    }
  });

  it('lists the field errors of an invalid study in a link and keeps the default study', async () => {
    const study = JSON.parse(defaultStudy) as { vehicle: { bodies: { mass: number }[] } };
    study.vehicle.bodies[0]!.mass = -1;
    const { page, problems } = await open('#' + encodeStudy(JSON.stringify(study)));
    const text = await message(page);
    expect(text).toContain('is not a valid study');
    expect(text).toContain('vehicle.bodies[0].mass');
    await page.screenshot({ path: path.join(SHOTS, 'page-invalid-link.png'), clip: { x: 0, y: 0, width: 1280, height: 400 } });
    expect(await exported(page)).toBe(defaultStudy);
    expect(problems).toEqual([]);
    await page.close();
  });

  it('imports a study file, puts it in the URL, and rejects a malformed file with its line', async () => {
    const { page, problems } = await open();
    const study = JSON.parse(defaultStudy) as { name: string; track: { repeats: number } };
    study.name = 'Imported from a file';
    study.track.repeats = 3;
    const text = JSON.stringify(study, null, 2);
    const before = Number(await page.getAttribute('body', 'data-shown'));
    await page.setInputFiles('#import', { name: 'imported.json', mimeType: 'application/json', buffer: Buffer.from(text) });
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, before);
    expect(await page.textContent('#summary')).toContain('Track: 5 sections × 3, 750 m');
    expect(new URL(page.url()).hash).toBe('#' + encodeStudy(text));
    expect(await exported(page)).toBe(prettyJson(text) + '\n');

    await page.setInputFiles('#import', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{\n  "schema": 1,\n  "name": \n}') });
    await page.waitForSelector('#message:not([hidden])');
    const shown = await message(page);
    expect(shown).toContain('The file broken.json is not a valid study');
    expect(shown).toMatch(/line \d+/);
    expect(shown).toContain('"Imported from a file" stays on screen');
    expect(await exported(page)).toBe(prettyJson(text) + '\n');
    expect(problems).toEqual([]);
    await page.close();
  });
});
