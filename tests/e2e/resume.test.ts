// The kill/resume campaign of the page's study run: a short study (the default study on one T1
// section, 250 m; budget 8; 2 workers) run once without interruption, then again (the same study
// under another name, so it has a record of its own) with the page reloaded at RELOADS seeded
// seeded random moments while it runs (after a random number of evaluations, plus a random delay); each reload resumes from the IndexedDB record by itself. The
// interrupted run must end with the same evaluations as the uninterrupted one — the same ids,
// design points and values, bit for bit — each id once, one reference run; and whatever was
// stored at a reload is still there at the end, unchanged (its wall time too: never evaluated
// again). RAILOPT_RESUME_RELOADS and RAILOPT_RESUME_SEED give a longer or another campaign.

import { readFileSync } from 'node:fs';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { beforeAll, describe, expect, it } from 'vitest';
import initWasm, { default_study } from '../../worker/pkg/railopt.js';
import { encodeStudy } from '../../web/share';
import { useBrowser } from './harness';

const ROOT = path.resolve(import.meta.dirname, '../..');
const { open } = useBrowser();
const RELOADS = Number(process.env.RAILOPT_RESUME_RELOADS ?? 3);
const SEED = Number(process.env.RAILOPT_RESUME_SEED ?? 518);
const BUDGET = 8;

let base: Record<string, unknown> & { name: string; track: { repeats: number } };

beforeAll(async () => {
  await initWasm({ module_or_path: readFileSync(path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm')) });
  base = JSON.parse(default_study());
  base.track.repeats = 1;
});

function link(name: string): string {
  return '#' + encodeStudy(JSON.stringify({ ...base, name }, null, 2));
}

interface Entry {
  id: number | null;
  role: string;
  x: number[];
  f: number | null;
  dp: number | null;
  wall_ms: number;
}

/** The stored evaluations of the study called `name`, in stored order, read from IndexedDB in the page. */
async function stored(page: Page, name: string): Promise<{ status: string; evaluations: Entry[] } | null> {
  return page.evaluate(
    (wanted) =>
      new Promise<{ status: string; evaluations: Entry[] } | null>((resolve, reject) => {
        const request = indexedDB.open('railopt');
        request.onerror = () => reject(request.error);
        request.onsuccess = () => {
          const db = request.result;
          const all = db.transaction('studies', 'readonly').objectStore('studies').getAll();
          all.onerror = () => reject(all.error);
          all.onsuccess = () => {
            db.close();
            const record = (all.result as { name: string; status: string; evaluations: Entry[] }[]).find((r) => r.name === wanted);
            const finite = (v: number | null) => (typeof v === 'number' && Number.isFinite(v) ? v : null);
            resolve(
              record
                ? {
                    status: record.status,
                    evaluations: record.evaluations.map((e) => ({ id: e.id, role: e.role, x: e.x, f: finite(e.f), dp: finite(e.dp), wall_ms: e.wall_ms })),
                  }
                : null,
            );
          };
        };
      }),
    name,
  );
}

async function startRun(page: Page): Promise<void> {
  await page.waitForSelector('#run-start:not([disabled])');
  await page.fill('#run-budget', String(BUDGET));
  await page.fill('#run-workers', '2');
  await page.click('#run-start');
}

/** xorshift32. */
function rng(seed: number): () => number {
  let state = seed >>> 0 || 1;
  return () => {
    state ^= state << 13;
    state >>>= 0;
    state ^= state >>> 17;
    state ^= state << 5;
    state >>>= 0;
    return state / 0x1_0000_0000;
  };
}

/** The GLODS evaluations by id (the facts compared between the runs). */
function byId(evaluations: Entry[]): Map<number, { x: number[]; f: number | null; dp: number | null }> {
  return new Map(evaluations.filter((e) => e.role === 'glods').map((e) => [e.id!, { x: e.x, f: e.f, dp: e.dp }]));
}

describe('the study run across reloads at random moments', () => {
  it(`ends with the evaluations of the uninterrupted run, none repeated, none lost (${RELOADS} reloads, seed ${SEED})`, async () => {
    const started = Date.now();
    // The uninterrupted run.
    const whole = await open(link('e2e resume: uninterrupted'));
    await startRun(whole.page);
    await whole.page.waitForSelector('#run[data-status="finished"]', { timeout: 60_000 });
    const reference = (await stored(whole.page, 'e2e resume: uninterrupted'))!;
    const wholeMs = Date.now() - started;
    expect(whole.problems).toEqual([]);
    await whole.page.close();

    // The same study, reloaded at random moments.
    const name = 'e2e resume: reloaded';
    const next = rng(SEED);
    const { page, problems } = await open(link(name));
    await startRun(page);
    await page.waitForSelector('#run[data-phase="running"]');
    const snapshots: Entry[][] = [];
    let reloads = 0;
    // The moments: after a random number of evaluations (0: during the reference run), then a
    // random delay, so that some reloads hit points in flight and some the writes themselves.
    const moments = Array.from({ length: RELOADS }, () => ({ done: Math.floor(next() * (BUDGET - 1)), ms: Math.floor(next() * 1500) })).sort(
      (a, b) => a.done - b.done,
    );
    for (const moment of moments) {
      await page.waitForFunction((n) => Number(document.getElementById('run')!.dataset.done) >= n, moment.done, { timeout: 60_000 });
      await page.waitForTimeout(moment.ms);
      if ((await page.getAttribute('#run', 'data-status')) === 'finished') break;
      await page.reload();
      reloads += 1;
      await page.waitForSelector('body[data-state="ready"]');
      // What survived this reload, read before the resumed run adds to it.
      snapshots.push((await stored(page, name))!.evaluations);
      await page.waitForSelector('#run[data-phase="running"], #run[data-status="finished"]', { timeout: 30_000 });
    }
    await page.waitForSelector('#run[data-status="finished"]', { timeout: 60_000 });
    const final = (await stored(page, name))!;
    console.log(
      `uninterrupted run ${wholeMs} ms; ${reloads} reloads at ${JSON.stringify(moments)}, stored at each: ${snapshots.map((s) => s.filter((e) => e.role === 'glods').length).join(', ')}; all in ${Date.now() - started} ms`,
    );
    expect(reloads, 'reloads made while the run was going').toBeGreaterThanOrEqual(Math.min(3, RELOADS));

    // The same evaluations as the uninterrupted run: ids, points, values.
    const ids = final.evaluations.filter((e) => e.role === 'glods').map((e) => e.id);
    expect(new Set(ids).size, 'each id once').toBe(ids.length);
    expect([...ids].sort((a, b) => a! - b!)).toEqual(Array.from({ length: BUDGET }, (_, k) => k));
    expect(final.evaluations.filter((e) => e.role === 'reference')).toHaveLength(1);
    expect(byId(final.evaluations)).toEqual(byId(reference.evaluations));
    // None lost, none evaluated again: what was stored at a reload is there at the end, unchanged.
    const finalById = new Map(final.evaluations.map((e) => [e.id, e]));
    for (const [k, snapshot] of snapshots.entries()) {
      for (const e of snapshot) expect(finalById.get(e.id), `reload ${k + 1}: evaluation ${e.id ?? 'reference'}`).toEqual(e);
    }
    // The last session evaluated exactly the points not stored when it opened the record.
    const card = await page.evaluate(() => ({ ...document.getElementById('run')!.dataset }));
    if (reloads > 0) expect(Number(card.launched) + Number(card.opened), 'launched + opened in the last session').toBe(BUDGET + (snapshots.at(-1)!.some((e) => e.role === 'reference') ? 0 : 1));
    expect(problems).toEqual([]);
    await page.close();
  }, 120_000);
});
