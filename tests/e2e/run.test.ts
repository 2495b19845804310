// End-to-end tests of the study run card (web/run-view.ts, web/study-run.ts) in the built page:
// a small study (the default study on one T1 section, 250 m; budget 8; 2 workers) runs to
// completion in the page's workers and is stored in IndexedDB; a reload mid-run resumes without
// losing or repeating an evaluation (the stored ids and wall times before and after); cancel
// terminates the busy workers (no further progress, none busy), and Resume finishes the run
// (budget 6 there); the run card's worker count sizes the page's one pool (the studies' estimate
// follows it); a sensitivity study started while the run is in flight runs in the same pool
// (never more pool workers than the run card's count), the run's Cancel leaves the study's case
// running, the study's Cancel leaves the run running to completion. A paused run whose GLODS state
// carries the newer configuration fields (stop, surrogate, quadratic_model_every) is written back
// to IndexedDB and read unchanged, shows its local minima, and Resume finishes it.
// No console or worker errors throughout.

import { readFileSync } from 'node:fs';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { beforeAll, describe, expect, it } from 'vitest';
import initWasm, { default_study } from '../../worker/pkg/railopt.js';
import { encodeStudy } from '../../web/share';
import { SHOTS, useBrowser } from './harness';

const ROOT = path.resolve(import.meta.dirname, '../..');
const { open } = useBrowser();

/** The default study on one T1 section (250 m), named so each test has its own stored run. */
let base: Record<string, unknown> & { name: string; track: { repeats: number } };

beforeAll(async () => {
  await initWasm({ module_or_path: readFileSync(path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm')) });
  base = JSON.parse(default_study());
  base.track.repeats = 1;
});

function link(name: string): string {
  return '#' + encodeStudy(JSON.stringify({ ...base, name }, null, 2));
}

interface Stored {
  status: string;
  finish_message: string | null;
  reference: number;
  ids: number[];
  wall: Record<number, number>;
  f: Record<number, number | null>;
}

/** The stored run of the study called `name`, read from IndexedDB in the page. */
async function stored(page: Page, name: string): Promise<Stored | null> {
  return page.evaluate(
    (wanted) =>
      new Promise<Stored | null>((resolve, reject) => {
        const request = indexedDB.open('railopt');
        request.onerror = () => reject(request.error);
        request.onsuccess = () => {
          const db = request.result;
          const all = db.transaction('studies', 'readonly').objectStore('studies').getAll();
          all.onerror = () => reject(all.error);
          all.onsuccess = () => {
            db.close();
            type Entry = { id: number | null; role: string; wall_ms: number; f: number };
            const record = (all.result as { name: string; status: string; finish_message: string | null; evaluations: Entry[] }[]).find(
              (r) => r.name === wanted,
            );
            if (!record) return resolve(null);
            const glods = record.evaluations.filter((e) => e.role === 'glods');
            resolve({
              status: record.status,
              finish_message: record.finish_message,
              reference: record.evaluations.filter((e) => e.role === 'reference').length,
              ids: glods.map((e) => e.id!),
              wall: Object.fromEntries(glods.map((e) => [e.id!, e.wall_ms])),
              f: Object.fromEntries(glods.map((e) => [e.id!, Number.isFinite(e.f) ? e.f : null])),
            });
          };
        };
      }),
    name,
  );
}

/** The whole stored record of the study called `name`, as IndexedDB gives it back. */
async function rawRecord(page: Page, name: string): Promise<Record<string, unknown> | null> {
  return page.evaluate(
    (wanted) =>
      new Promise<Record<string, unknown> | null>((resolve, reject) => {
        const request = indexedDB.open('railopt');
        request.onerror = () => reject(request.error);
        request.onsuccess = () => {
          const db = request.result;
          const all = db.transaction('studies', 'readonly').objectStore('studies').getAll();
          all.onerror = () => reject(all.error);
          all.onsuccess = () => {
            db.close();
            resolve((all.result as Record<string, unknown>[]).find((r) => r.name === wanted) ?? null);
          };
        };
      }),
    name,
  );
}

interface PoolView {
  size: number;
  busy: number;
  queued: number;
  states: { index: number; group: string | null; done: number; generation: number }[];
}

/** The page's one pool, through the page's test hook. */
async function poolOf(page: Page): Promise<PoolView> {
  return page.evaluate(() => (window as unknown as { __railopt: { pool(): PoolView } }).__railopt.pool());
}

async function card(page: Page): Promise<Record<string, string>> {
  return page.evaluate(() => ({ ...document.getElementById('run')!.dataset }) as Record<string, string>);
}

async function startRun(page: Page, budget: number, workers: number): Promise<void> {
  await page.waitForSelector('#run-start:not([disabled])');
  await page.fill('#run-budget', String(budget));
  await page.fill('#run-workers', String(workers));
  await page.click('#run-start');
}

const sorted = (ids: number[]) => [...ids].sort((a, b) => a - b);
const range = (n: number) => Array.from({ length: n }, (_, k) => k);

describe('the study run', () => {
  it('runs a small study to completion in two workers and stores every evaluation', async () => {
    const { page, problems } = await open(link('e2e: complete run'));
    await page.evaluate(() => {
      const run = document.getElementById('run')!;
      const w = window as unknown as { maxBusy: number };
      w.maxBusy = 0;
      new MutationObserver(() => (w.maxBusy = Math.max(w.maxBusy, Number(run.dataset.busy)))).observe(run, { attributes: true });
    });
    // The budget field shows the study's budget (Table 8's 431) and the poll batch 2n until changed.
    expect(await page.inputValue('#run-budget')).toBe('431');
    expect(await page.inputValue('#run-poll-batch')).toBe('8');
    // A bad setting is named next to its field and nothing starts.
    await page.fill('#run-workers', '0');
    await page.click('#run-start');
    expect(await page.textContent('#run-workers-error')).toBe('must be from 1 to 64');
    expect(await page.getAttribute('#run-workers', 'aria-invalid')).toBe('true');
    await page.fill('#run-budget', '8.5');
    expect(await page.textContent('#run-budget-error')).toBe('must be a whole number from 1 to 100000');
    expect(await card(page)).toMatchObject({ phase: 'idle', status: 'none', launched: '0' });
    await startRun(page, 8, 2);
    expect(await page.isHidden('#run-workers-error')).toBe(true);
    await page.waitForSelector('#run[data-phase="running"]');
    // Progress bars move while it runs.
    await page.waitForFunction(() => [...document.querySelectorAll<HTMLProgressElement>('#run-slots progress')].some((p) => p.value > 0));
    await page.locator('#run').screenshot({ path: path.join(SHOTS, 'run-running.png') });
    await page.waitForSelector('#run[data-status="finished"]', { timeout: 45_000 });
    const record = (await stored(page, 'e2e: complete run'))!;
    expect(record.status).toBe('finished');
    expect(record.finish_message).toMatch(/budget of 8/);
    expect(record.reference).toBe(1);
    expect(sorted(record.ids)).toEqual(range(8));
    expect(await page.evaluate(() => (window as unknown as { maxBusy: number }).maxBusy), 'workers busy at once').toBe(2);
    const facts = await page.evaluate(() =>
      Object.fromEntries([...document.querySelectorAll<HTMLElement>('#run-facts dd')].map((dd) => [dd.dataset.fact, dd.textContent])),
    );
    expect(facts.Evaluations).toMatch(/^8 \/ 8/);
    expect(facts['Best f']).toMatch(/\(#\d+\) at k_PS,long = /);
    expect(facts.GLODS).toMatch(/budget of 8/);
    expect(Number(facts['Per minute'])).toBeGreaterThan(0);
    expect(await card(page)).toMatchObject({ phase: 'finished', busy: '0', done: '8', launched: '9' });
    await page.locator('#run').screenshot({ path: path.join(SHOTS, 'run-finished.png') });
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(200);
    await page.locator('#run').screenshot({ path: path.join(SHOTS, 'run-finished-phone.png') });
    expect(problems).toEqual([]);
    await page.close();
  });

  it('resumes after a reload mid-run without losing or repeating an evaluation', async () => {
    const name = 'e2e: reload mid-run';
    const first = await open(link(name));
    await startRun(first.page, 8, 2);
    await first.page.waitForFunction(() => Number(document.getElementById('run')!.dataset.done) >= 3, undefined, { timeout: 30_000 });
    const before = (await stored(first.page, name))!;
    expect(before.status).toBe('running');
    await first.page.reload();
    await first.page.waitForSelector('body[data-state="ready"]');
    // The stored run resumed by itself.
    await first.page.waitForSelector('#run[data-status="finished"]', { timeout: 45_000 });
    const after = (await stored(first.page, name))!;
    const resumed = await card(first.page);
    // Every id once; what was stored before the reload is still there, from the same run (its
    // wall time and value); the resumed page evaluated exactly the points not stored.
    expect(sorted(after.ids)).toEqual(range(8));
    expect(after.reference).toBe(1);
    for (const id of before.ids) {
      expect(after.wall[id], `#${id} wall time`).toBe(before.wall[id]);
      expect(after.f[id], `#${id} f`).toBe(before.f[id]);
    }
    expect(Number(resumed.opened)).toBeGreaterThanOrEqual(before.ids.length);
    expect(Number(resumed.launched) + Number(resumed.opened)).toBe(8);
    expect(first.problems).toEqual([]);
    await first.page.close();
  });

  it('stores a run whose GLODS state has the new configuration fields, reads it back unchanged, resumes it and shows its local minima', async () => {
    const name = 'e2e: state fields round trip';
    const optimiser = { ...(base.optimiser as Record<string, unknown>), stop: 'converged' };
    const { page, problems } = await open('#' + encodeStudy(JSON.stringify({ ...base, name, optimiser }, null, 2)));
    await startRun(page, 3, 2);
    await page.waitForFunction(() => Number(document.getElementById('run')!.dataset.done) >= 1, undefined, { timeout: 30_000 });
    await page.click('#run-pause');
    await page.waitForSelector('#run[data-phase="paused"]', { timeout: 30_000 });
    const record = (await rawRecord(page, name))!;
    expect(record.status).toBe('paused');
    const config = (JSON.parse(record.glods_state as string) as { config: Record<string, unknown> }).config;
    expect(config).toMatchObject({ stop: 'converged', surrogate: 'rbf', quadratic_model_every: 4, budget: 3 });
    // Written back through IndexedDB as it is and read again: the same record, field for field.
    await page.evaluate(
      (value) =>
        new Promise<void>((resolve, reject) => {
          const request = indexedDB.open('railopt');
          request.onerror = () => reject(request.error);
          request.onsuccess = () => {
            const db = request.result;
            const tx = db.transaction('studies', 'readwrite');
            tx.objectStore('studies').put(value);
            tx.oncomplete = () => (db.close(), resolve());
            tx.onerror = () => reject(tx.error);
          };
        }),
      record,
    );
    expect(await rawRecord(page, name)).toEqual(record);
    await page.reload();
    await page.waitForSelector('body[data-state="ready"]');
    await page.waitForSelector('#run[data-status="paused"]');
    // The paused run's local minima, read from its state.
    await page.waitForSelector('#results-minima caption', { timeout: 10_000 });
    await page.click('#run-resume');
    await page.waitForSelector('#run[data-status="finished"]', { timeout: 45_000 });
    const after = (await rawRecord(page, name))!;
    expect((after.evaluations as { role: string; id: number }[]).filter((e) => e.role === 'glods').map((e) => e.id).sort()).toEqual(range(3));
    expect((JSON.parse(after.glods_state as string) as { config: Record<string, unknown> }).config).toMatchObject({ stop: 'converged', surrogate: 'rbf', quadratic_model_every: 4 });
    expect(await page.textContent('#results-minima caption')).toBe('Local minima found (GLODS active points)');
    const rows = await page.$$eval('#results-minima tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
    expect(rows.length).toBeGreaterThan(0);
    expect(rows[0]![0]).toBe('1');
    expect(rows[0]!.at(-2)).toMatch(/^(yes|no)$/);
    expect(problems).toEqual([]);
    await page.close();
  });

  it('cancels: the busy workers stop, nothing more arrives, and Resume finishes the run', async () => {
    const name = 'e2e: cancel';
    const { page, problems } = await open(link(name));
    await startRun(page, 6, 2);
    await page.waitForFunction(() => Number(document.getElementById('run')!.dataset.done) >= 1, undefined, { timeout: 30_000 });
    await page.waitForSelector('#run[data-busy="2"]');
    await page.click('#run-cancel');
    await page.waitForSelector('#run[data-phase="cancelled"][data-busy="0"]', { timeout: 2_000 });
    const cancelled = (await stored(page, name))!;
    expect(cancelled.status).toBe('cancelled');
    const done = (await card(page)).done;
    await page.waitForTimeout(1_500);
    expect((await card(page)).done, 'no evaluation arrives after cancel').toBe(done);
    expect((await stored(page, name))!.ids).toEqual(cancelled.ids);
    expect(await page.$$eval('#run-slots .slot-label', (labels) => labels.map((l) => l.textContent))).toEqual(['idle', 'idle']);
    await page.click('#run-resume');
    await page.waitForSelector('#run[data-status="finished"]', { timeout: 45_000 });
    const finished = (await stored(page, name))!;
    expect(sorted(finished.ids)).toEqual(range(6));
    for (const id of cancelled.ids) expect(finished.wall[id]).toBe(cancelled.wall[id]);
    expect(problems).toEqual([]);
    await page.close();
  });

  it('keeps running when another study is shown, and takes that study when the run ends', async () => {
    const name = 'e2e: switch while running';
    const { page, problems } = await open(link(name));
    await startRun(page, 1, 2);
    await page.waitForSelector('#run[data-phase="running"]');
    const shown = Number(await page.getAttribute('body', 'data-shown'));
    await page.selectOption('#scenario', 'T2');
    await page.waitForFunction((n) => Number(document.body.dataset.shown) > n, shown);
    expect(await page.textContent('#run-status')).toContain('The study on screen changed');
    expect((await card(page)).phase).toBe('running');
    await page.waitForSelector('#run[data-status="none"]', { timeout: 45_000 });
    expect((await stored(page, name))!).toMatchObject({ status: 'finished', reference: 1, ids: [0] });
    expect(await page.textContent('#run-status')).toMatch(/^No run of this study yet/);
    expect(await page.inputValue('#run-budget')).toBe('431');
    expect(problems).toEqual([]);
    await page.close();
  });

  it('runs a preliminary study in the run\'s pool while the run is in flight; each Cancel stops only its own tasks', async () => {
    const name = 'e2e: shared pool';
    const { page, problems } = await open(link(name));
    const SENS = '#studies-sensitivity';
    const SENS_GROUP = 'studies: sensitivity';
    const RUN_GROUP = 'study run';
    // The sensitivity of every design variable (53 runs): far longer than the test; it only has to be in flight.
    await page.click('[data-tab="sensitivity"]');
    await page.fill(`${SENS} .studies-field input >> nth=0`, '1');
    await page.fill(`${SENS} .studies-field.wide input >> nth=1`, '');
    // The run card's worker count sizes the pool the studies use, and their estimate follows it.
    await page.waitForSelector('#run-start:not([disabled])');
    for (const workers of ['3', '2']) {
      await page.fill('#run-workers', workers);
      expect(await card(page)).toMatchObject({ poolSize: workers });
      await page.waitForFunction(
        ({ selector, n }) => new RegExp(`^53 runs.* on ${n} workers`).test(document.querySelector(`${selector} .studies-estimate`)?.textContent ?? ''),
        { selector: SENS, n: workers },
        { timeout: 10_000 },
      );
    }
    await startRun(page, 6, 2);
    await page.waitForFunction(() => Number(document.getElementById('run')!.dataset.done) >= 1, undefined, { timeout: 30_000 });
    expect(await card(page)).toMatchObject({ poolSize: '2' });
    await page.click(`${SENS} .studies-run`);
    await page.waitForSelector(`${SENS}[data-run="running"] .studies-workers li.mine`, { timeout: 20_000 });
    const shared = await poolOf(page);
    expect(shared.size, 'the studies run in the run card\'s pool').toBe(2);
    expect(shared.states.map((s) => s.group)).toContain(SENS_GROUP);
    expect((await card(page)).phase, 'the run goes on beside the study').toBe('running');
    // The solver worker and the two of the pool: no pool of its own for the studies (a terminated
    // worker leaves Playwright's list when its close event arrives, hence the poll).
    await expect.poll(() => page.workers().length, { timeout: 2_000 }).toBeLessThanOrEqual(3);

    // Cancel the run: the sensitivity's case in flight keeps its worker and finishes.
    await page.waitForFunction(
      () => (window as unknown as { __railopt: { pool(): PoolView } }).__railopt.pool().states.some((s) => s.group === 'studies: sensitivity'),
    );
    const before = (await poolOf(page)).states.find((s) => s.group === SENS_GROUP)!;
    await page.click('#run-cancel');
    await page.waitForSelector('#run[data-phase="cancelled"][data-busy="0"]', { timeout: 2_000 });
    const afterCancel = await poolOf(page);
    expect(afterCancel.states.some((s) => s.group === RUN_GROUP), 'no run point left in the pool').toBe(false);
    expect(afterCancel.states[before.index]!.generation, 'the study\'s worker was not replaced').toBe(before.generation);
    expect(await page.getAttribute(SENS, 'data-run')).toBe('running');
    await page.waitForFunction(
      ({ index, done }) => (window as unknown as { __railopt: { pool(): PoolView } }).__railopt.pool().states[index]!.done > done,
      { index: before.index, done: before.done },
      { timeout: 30_000 },
    );
    expect((await poolOf(page)).states[before.index]!.generation).toBe(before.generation);

    // Resume the run: both share the two workers; then cancel the study, and the run finishes.
    await page.click('#run-resume');
    await page.waitForFunction(
      () => {
        const groups = (window as unknown as { __railopt: { pool(): PoolView } }).__railopt.pool().states.map((s) => s.group);
        return groups.includes('study run') && groups.includes('studies: sensitivity');
      },
      undefined,
      { timeout: 30_000 },
    );
    await expect.poll(() => page.workers().length, { timeout: 2_000 }).toBeLessThanOrEqual(3);
    const running = (await card(page)).done;
    await page.click(`${SENS} .studies-cancel`);
    await page.waitForSelector(`${SENS}[data-run="cancelled"]`, { timeout: 5_000 });
    expect((await poolOf(page)).states.some((s) => s.group === SENS_GROUP), 'no sensitivity case left').toBe(false);
    expect((await card(page)).phase).toBe('running');
    await page.waitForSelector('#run[data-status="finished"]', { timeout: 45_000 });
    expect(Number((await card(page)).done)).toBeGreaterThan(Number(running));
    const finished = (await stored(page, name))!;
    expect(sorted(finished.ids)).toEqual(range(6));
    expect(finished.reference).toBe(1);
    expect(problems).toEqual([]);
    await page.close();
  }, 120_000);
});
