// End-to-end tests of the study editor, the #s2. share links and the offline page, against the
// built dist/ in headless Chromium (tests/e2e/harness.ts): an edited suspension group reaches the
// summary; invalid fields show their messages next to them and leave the study on screen; a
// copied link with evaluations restores the study and hands the evaluations to the page without
// recomputing; a damaged link shows its message; after one load the page starts offline.
// Screenshots (laptop and phone widths) go to test-results/.

import { readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { describe, expect, it } from 'vitest';
import type { EvaluationRecord, StudyRecord } from '../../web/records';
import { RESULTS_LINK_PREFIX, SHARE_DIGITS } from '../../web/share';
import { SHOTS, useBrowser } from './harness';

const { open } = useBrowser({ acceptDownloads: true });

async function exported(page: Page): Promise<string> {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export')]);
  return readFileSync(await download.path(), 'utf8');
}

async function shownCount(page: Page): Promise<number> {
  return Number(await page.getAttribute('body', 'data-shown'));
}

/** The message next to the field at `path` (null when hidden). */
async function fieldError(page: Page, path: string): Promise<string | null> {
  return page.evaluate((p) => {
    const node = [...document.querySelectorAll<HTMLElement>('#editor [data-error-for]')].find((n) => n.dataset.errorFor === p);
    return node && !node.hidden ? (node.textContent ?? '') : null;
  }, path);
}

function input(path: string): string {
  return `#editor [data-path="${path}"]`;
}

interface Study {
  name: string;
  vehicle: { bodies: { mass: number }[]; spring_dampers: { group: string; k: number }[] };
}

describe('the study editor', () => {
  it('applies a primary stiffness group k: every element of the group and the summary show it', async () => {
    const { page, problems } = await open();
    expect(await page.inputValue(input('group:ps_long.k'))).toBe('1000000');
    const before = await shownCount(page);
    await page.fill(input('group:ps_long.k'), '1.5e6');
    // The per-element table follows the group value.
    expect(await page.inputValue(input('vehicle.spring_dampers[0].k'))).toBe('1500000');
    await page.click('#editor-apply');
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, before);
    await page.waitForFunction(() => document.getElementById('editor-status')!.textContent!.startsWith('Applied'));
    const row = await page.locator('#summary tr', { hasText: 'ps_long (primary, longitudinal)' }).textContent();
    expect(row).toContain('1,500,000 N/m');
    const study = JSON.parse(await exported(page)) as Study;
    const ps = study.vehicle.spring_dampers.filter((e) => e.group === 'ps_long');
    expect(ps.length).toBe(8);
    expect(ps.every((e) => e.k === 1.5e6)).toBe(true);
    expect(study.vehicle.spring_dampers.filter((e) => e.group === 'ps_lat').every((e) => e.k !== 1.5e6)).toBe(true);
    await page.locator('#editor').screenshot({ path: path.join(SHOTS, 'editor-laptop.png') });
    expect(problems).toEqual([]);
    await page.close();
  });

  it('shows an invalid field’s message next to it and keeps the study on screen', async () => {
    const { page, problems } = await open();
    const study = await exported(page);
    const before = await shownCount(page);
    // A negative mass: the solver's message, next to the mass of body 2.
    await page.fill(input('vehicle.bodies[2].mass'), '-5');
    await page.waitForFunction(() => document.querySelector('#editor [data-error-for="vehicle.bodies[2].mass"]:not([hidden])'));
    expect(await fieldError(page, 'vehicle.bodies[2].mass')).toBe('must be > 0 (got -5)');
    await page.click('#editor-apply');
    await page.waitForFunction(() => document.getElementById('editor-status')!.textContent!.startsWith('Not applied'));
    expect(await page.textContent('#editor-status')).toBe('Not applied: the study has 1 error');
    // A number that is not one: its own message at once, before the solver sees anything.
    await page.fill(input('track.gauge'), '1,435');
    expect(await fieldError(page, 'track.gauge')).toBe('"1,435" is not a number: use a point as the decimal separator');
    await page.fill(input('optimiser.budget'), 'many');
    expect(await fieldError(page, 'optimiser.budget')).toBe('"many" is not a number');
    await page.click('#editor-apply');
    expect(await page.textContent('#editor-status')).toBe('Not applied: 2 fields are not valid (see the messages next to them)');
    // A cross-field rule with no single input: a curve that no longer continues its transition
    // shows on the section's row.
    await page.fill(input('vehicle.bodies[2].mass'), '1500');
    await page.fill(input('track.sections[2].radius'), '500');
    await page.waitForFunction(() => document.querySelector('#editor [data-error-for="track.sections[2]"]:not([hidden])'));
    expect(await fieldError(page, 'track.sections[2]')).toContain('curvature 0.002 1/m does not continue the end of the previous section (0.001 1/m)');
    expect(await page.textContent('#editor-problems')).toMatch(/errors?, shown next to/);
    await page.locator('#editor').screenshot({ path: path.join(SHOTS, 'editor-errors.png') });
    expect(await shownCount(page)).toBe(before);
    expect(await exported(page)).toBe(study);
    expect(problems).toEqual([]);
    await page.close();
  });
});

/** A record of the study on screen with `count` evaluations (the codec carries any numbers). */
function resultsFor(study: string, count: number): StudyRecord {
  const evaluations: EvaluationRecord[] = Array.from({ length: count }, (_, n) => ({
    id: n === 0 ? null : n - 1,
    role: n === 0 ? 'reference' : 'glods',
    x: [1e6 + 1234.5678 * n, 1e6, 0.7e6 + n / 3, 0.5 + n / 7],
    f: n === 2 ? Infinity : 154.123456789 - n / 9,
    dp: 3.14159265 + n,
    nca: 0.5 + n / 7,
    speed: 33.3333333 + n / 11,
    penalty: 1.23456789,
    derailed: n === 2,
    derailment_reason: n === 2 ? 'wheel lift on w1 left (Q < 0) at 412.5 m — a long reason text that is cut at eighty characters' : null,
    failed: null,
    cv_table: null,
    wall_ms: 1000,
    steps: 5000,
  }));
  return { key: 'k', name: 'n', study, design: null as never, weights: null, glods_state: null, evaluations, status: 'finished', finish_message: null, workers: 1, created: 0, updated: 0 };
}

describe('design variables and profiles', () => {
  it('picks a Table 6 variable with χ bounds, checks χ, and a points profile needs its points', async () => {
    const { page, problems } = await open();
    await page.check('#editor [data-design="ss_vert.c"]');
    // Picked with the paper's χ = 0.1 (Table 7): bounds 0.1·v0 … 1.9·v0 around v0 = 50 000 N·s/m.
    expect(await page.inputValue(input('design_variables[4].chi'))).toBe('0.1');
    await page.fill(input('design_variables[4].chi'), '1.5');
    await page.waitForFunction(() => document.querySelector('#editor [data-error-for="design_variables[4].chi"]:not([hidden])'));
    expect(await fieldError(page, 'design_variables[4].chi')).toBe('must be > 0 and < 1 (got 1.5)');
    await page.fill(input('design_variables[4].chi'), '0.1');
    // A wheel profile of imported points without points: the message at its import control.
    await page.selectOption(input('wheel_rail.wheel_profile.kind'), 'points');
    await page.waitForFunction(() => document.querySelector('#editor [data-error-for="wheel_rail.wheel_profile.points_mm"]:not([hidden])'));
    expect(await fieldError(page, 'wheel_rail.wheel_profile.points_mm')).toBe('needs at least 4 points (got 0)');
    await page.selectOption(input('wheel_rail.wheel_profile.kind'), 's1002');
    const before = await shownCount(page);
    await page.click('#editor-apply');
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, before);
    const summary = (await page.textContent('#summary')) ?? '';
    expect(summary).toContain('Design variables: 5');
    const row = await page.locator('#summary tr', { hasText: 'ss_vert c' }).textContent();
    expect(row).toContain('χ = 0.1');
    expect(row).toContain('5,000');
    expect(row).toContain('95,000');
    expect(problems).toEqual([]);
    await page.close();
  });
});

describe('imported irregularities', () => {
  it('embeds a measured irregularity CSV as samples, and the track summary uses it', async () => {
    const { page, problems } = await open();
    await page.selectOption(input('track.irregularities.kind'), 'samples');
    // A measurement over the whole 2000 m track every 0.5 m: 1 mm lateral and vertical waves of
    // 20 m wavelength on both rails (inside the D1 band, 3–25 m, of EN 13848).
    const lines = ['# measured test record', 's,left_lateral,left_vertical,right_lateral,right_vertical'];
    for (let i = 0; i <= 4000; i += 1) {
      const s = i / 2;
      const w = Math.sin((2 * Math.PI * s) / 20).toFixed(4);
      lines.push(`${s},${w},${w},${w},${w}`);
    }
    await page.setInputFiles('#editor [data-import="irregularities"]', { name: 'measured.csv', mimeType: 'text/csv', buffer: Buffer.from(lines.join('\n')) });
    await page.waitForFunction(() => document.querySelector('#editor .ed-import')?.textContent?.includes('4001 samples'));
    const before = await shownCount(page);
    await page.click('#editor-apply');
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, before);
    const summary = (await page.textContent('#summary')) ?? '';
    expect(summary).toContain('measured, 4001 samples embedded in the study');
    // The std of a 1 mm sine is 1/√2 = 0.707 mm where the record is faded in fully.
    expect(summary).toMatch(/left lateral 0\.[67]\d* mm/);
    // A damaged file: its line and column, next to the import control; the study stays.
    await page.selectOption(input('track.irregularities.kind'), 'samples');
    await page.setInputFiles('#editor [data-import="irregularities"]', {
      name: 'broken.csv',
      mimeType: 'text/csv',
      buffer: Buffer.from('s,left_lateral,left_vertical,right_lateral,right_vertical\n0,0,0,0,0\n1,0,zero,0,0\n'),
    });
    await page.waitForFunction(() => document.querySelector('#editor [data-error-for="track.irregularities.s"]:not([hidden])'));
    expect(await fieldError(page, 'track.irregularities.s')).toBe('broken.csv: line 3, column "left_vertical": "zero" is not a number');
    expect(problems).toEqual([]);
    await page.close();
  });

  it('scrolls to the editor from the nav bar without replacing the study link', async () => {
    const { page, problems } = await open();
    await page.click('#share');
    const hash = new URL(page.url()).hash;
    await page.click('nav a[href="#editor"]');
    expect(new URL(page.url()).hash).toBe(hash);
    expect(await page.evaluate(() => document.getElementById('editor')!.getBoundingClientRect().top)).toBeLessThan(50);
    expect(problems).toEqual([]);
    await page.close();
  });
});

describe('share links', () => {
  it('restores the study and the evaluations of a copied #s2. link in a new page', async () => {
    const { page, problems } = await open();
    const before = await shownCount(page);
    await page.fill(input('name'), 'Shared with results');
    await page.fill(input('group:ss_lat.k'), '800000');
    await page.click('#editor-apply');
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, before);
    const study = await exported(page);
    const record = resultsFor(study, 5);
    await page.evaluate((r) => (window as unknown as { __railopt: { provideResults(r: unknown): void } }).__railopt.provideResults(r), record);
    await page.click('#share');
    const hash = new URL(page.url()).hash;
    expect(hash.startsWith('#' + RESULTS_LINK_PREFIX)).toBe(true);
    // The status line follows the clipboard write, which is asynchronous.
    await page.waitForFunction(() => document.getElementById('status')!.textContent!.includes('with 5 evaluations'));

    const reopened = await open(hash);
    // The page is ready once the study is shown; the evaluations follow (after study_design).
    await reopened.page.waitForFunction(() => (window as unknown as { __railopt: { sharedResults(): unknown } }).__railopt.sharedResults() !== null);
    expect(await exported(reopened.page)).toBe(study);
    expect(await reopened.page.inputValue(input('name'))).toBe('Shared with results');
    expect(await reopened.page.textContent('#status')).toContain('5 evaluations from the link');
    const shared = (await reopened.page.evaluate(() =>
      (window as unknown as { __railopt: { sharedResults(): unknown } }).__railopt.sharedResults(),
    )) as StudyRecord;
    expect(shared.evaluations.length).toBe(5);
    expect(shared.design.variables.map((v) => v.label)).toEqual(['k_PS,long', 'k_PS,lat', 'k_SS,lat', 'NCA']);
    const bound = 0.5 * 10 ** (1 - SHARE_DIGITS);
    shared.evaluations.forEach((e, n) => {
      const original = record.evaluations[n]!;
      expect(e.id).toBe(original.id);
      expect(e.role).toBe(original.role);
      expect(e.derailed).toBe(original.derailed);
      for (const key of ['dp', 'nca', 'speed', 'penalty'] as const) {
        expect(Math.abs(e[key] - original[key]), `${key} of ${n}: ${e[key]} vs ${original[key]}`).toBeLessThanOrEqual(bound * Math.abs(original[key]));
      }
      e.x.forEach((x, i) => expect(Math.abs(x - original.x[i]!), `x[${i}] of ${n}`).toBeLessThanOrEqual(bound * Math.abs(original.x[i]!)));
    });
    // f of the derailed point is +∞ (eq. 18); JSON through page.evaluate turns it into null.
    expect(shared.evaluations[2]!.f === null || shared.evaluations[2]!.f === Infinity).toBe(true);
    expect(shared.evaluations[2]!.derailment_reason!.length).toBe(80);
    expect([...problems, ...reopened.problems]).toEqual([]);
    await page.close();
    await reopened.page.close();
  });

  it('shows the message of a damaged #s2. link and of an unknown version', async () => {
    const { page } = await open();
    await page.evaluate((r) => (window as unknown as { __railopt: { provideResults(r: unknown): void } }).__railopt.provideResults(r), resultsFor(await exported(page), 3));
    await page.click('#share');
    const hash = new URL(page.url()).hash;
    expect(hash.startsWith('#' + RESULTS_LINK_PREFIX)).toBe(true);
    await page.close();
    const middle = Math.floor(hash.length / 2);
    for (const [fragment, expected] of [
      [hash.slice(0, middle) + (hash[middle] === 'A' ? 'B' : 'A') + hash.slice(middle + 1), /This study link cannot be opened: the link is damaged/],
      ['#s9.AAAA', /format version 9 \(#s9\.\), this page reads versions 1 and 2/],
    ] as const) {
      const opened = await open(fragment);
      const text = await opened.page.evaluate(() => document.getElementById('message')!.textContent);
      expect(text).toMatch(expected);
      expect(text).toContain('The default study is shown instead.');
      expect(opened.problems).toEqual([]);
      await opened.page.close();
    }
  });
});

describe('the static site', () => {
  it('builds hashed file names and a service worker that lists every file of the build', () => {
    const dist = path.resolve(import.meta.dirname, '../../dist');
    const files = readdirSync(path.join(dist, 'assets')).map((name) => `./assets/${name}`);
    for (const file of files) expect(file, 'an asset name carries a content hash').toMatch(/-[A-Za-z0-9_-]{8}\.(js|css|wasm)$/);
    const sw = readFileSync(path.join(dist, 'sw.js'), 'utf8');
    const listed = JSON.parse(/^const ASSETS = (\[.*\]);$/m.exec(sw)![1]!) as string[];
    expect(listed.sort()).toEqual(['./', './index.html', ...files].sort());
    expect(sw).toMatch(/^const CACHE = 'railopt-[0-9a-f]{16}';$/m);
  });

  it('loads and starts the solver offline after a first load', async () => {
    const { page, problems } = await open();
    await page.evaluate(async () => {
      await navigator.serviceWorker.ready;
      if (!navigator.serviceWorker.controller) {
        await new Promise((resolve) => navigator.serviceWorker.addEventListener('controllerchange', resolve, { once: true }));
      }
    });
    const context = page.context();
    await context.setOffline(true);
    try {
      await page.reload();
      await page.waitForSelector('body[data-state="ready"], body[data-state="failed"]', { timeout: 30_000 });
      expect(await page.getAttribute('body', 'data-state')).toBe('ready');
      expect(await page.textContent('#version')).toMatch(/^railopt solver \d+\.\d+\.\d+/);
      expect(await page.evaluate(() => navigator.onLine)).toBe(false);
      expect(await page.textContent('#summary')).toContain('Track: 5 sections × 8');
    } finally {
      await context.setOffline(false);
    }
    expect(problems).toEqual([]);
    await page.close();
  });

  it('is readable on a phone: the editor fits the width and its tables scroll', async () => {
    const { page, problems } = await open();
    await page.setViewportSize({ width: 390, height: 844 });
    // The plots follow the new width through ResizeObservers, a frame or two later.
    await page
      .waitForFunction(() => document.documentElement.scrollWidth <= document.documentElement.clientWidth, undefined, { timeout: 5000 })
      .catch(() => undefined);
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
    expect(overflow, 'horizontal overflow of the page at 390 px').toBeLessThanOrEqual(0);
    const table = await page.evaluate(() => {
      const wrap = document.querySelector<HTMLElement>('#editor [data-table="quantities"]')!;
      return { overflowX: getComputedStyle(wrap).overflowX, scrollWidth: wrap.scrollWidth, clientWidth: wrap.clientWidth };
    });
    expect(table.overflowX).toBe('auto');
    expect(table.scrollWidth, 'the Table 3 editor is wider than the phone and scrolls').toBeGreaterThan(table.clientWidth);
    await page.locator('#editor').screenshot({ path: path.join(SHOTS, 'editor-phone.png') });
    expect(problems).toEqual([]);
    await page.close();
  });
});
