// End-to-end test of "copying and opening the link restores the same study and
// results", with a real run: a small study (the default study on one T1 section, 250 m; budget
// 8; 2 workers, as tests/e2e/run.test.ts) runs to completion in the page's workers; "Copy link"
// puts an #s2. link on the clipboard (the same URL as in the box under the button); that URL,
// opened in a browser context of its own (a fresh profile: empty IndexedDB, so nothing can come
// from the store), shows the same study (the exported JSON, byte for byte) and the same results:
// as many evaluations, the same best f to the printed digits, the same texts of the cost, scatter
// and design captions, the evaluation list, the selected point's facts, its CV table (16 rows)
// and Table 8, and the three plots inked. Nothing is computed there: the run card has launched no
// evaluation, the page's pool has started no worker (only the page's own solver worker exists)
// and finished no task. The link carries the run's GLODS configuration and exact values, so the
// fresh page rebuilds the GLODS state by replay and takes the run over (finished, stored as the
// study's run; the same local minima table): raising the budget to 10 and resuming there gives
// the same two further evaluations (ids, points, values bit for bit) as resuming the original
// run. No console or worker errors on either page.

import { readFileSync } from 'node:fs';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { beforeAll, describe, expect, it } from 'vitest';
import initWasm, { default_study } from '../../worker/pkg/railopt.js';
import { RESULTS_LINK_PREFIX, encodeStudy } from '../../web/share';
import { SHOTS, ink, useBrowser } from './harness';

const ROOT = path.resolve(import.meta.dirname, '../..');
const browser = useBrowser({ acceptDownloads: true });

let study = '';

beforeAll(async () => {
  await initWasm({ module_or_path: readFileSync(path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm')) });
  const base = JSON.parse(default_study()) as { name: string; track: { repeats: number } };
  base.track.repeats = 1;
  base.name = 'e2e: shared run';
  study = JSON.stringify(base, null, 2);
});

async function exported(page: Page): Promise<string> {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export')]);
  return readFileSync(await download.path(), 'utf8');
}

/** What the results card prints: every text an engineer reads off it (wall times aside). */
async function printed(page: Page): Promise<Record<string, unknown>> {
  return page.evaluate(() => {
    const text = (selector: string) => document.querySelector(selector)?.textContent ?? null;
    const facts = [...document.querySelectorAll<HTMLElement>('#results .selected-facts dt')].map((dt) => [
      dt.textContent,
      dt.nextElementSibling?.textContent,
    ]);
    return {
      evaluations: document.getElementById('results')!.dataset.evaluations,
      heading: text('#results .results-status'),
      costCaption: text('#results-cost-caption'),
      scatterCaption: text('#results-scatter-caption'),
      designCaption: text('#results-design-caption'),
      list: [...document.querySelectorAll('#results-pick option')].map((o) => o.textContent),
      selected: (document.getElementById('results-pick') as HTMLSelectElement | null)?.value ?? null,
      facts: facts.filter(([term]) => term !== 'run'),
      cvRows: [...document.querySelectorAll('#results .cv-table tbody tr')].map((tr) => tr.textContent),
      table8: text('#results .table8'),
      minima: text('#results-minima'),
    };
  });
}

/** The stored GLODS evaluations (id, x, f) of the study called `name`, by id. */
async function glodsEvaluations(page: Page, name: string): Promise<{ id: number; x: number[]; f: number }[]> {
  return page.evaluate(
    (wanted) =>
      new Promise<{ id: number; x: number[]; f: number }[]>((resolve, reject) => {
        const request = indexedDB.open('railopt');
        request.onerror = () => reject(request.error);
        request.onsuccess = () => {
          const db = request.result;
          const all = db.transaction('studies', 'readonly').objectStore('studies').getAll();
          all.onerror = () => reject(all.error);
          all.onsuccess = () => {
            db.close();
            type Entry = { id: number; role: string; x: number[]; f: number };
            const record = (all.result as { name: string; evaluations: Entry[] }[]).find((r) => r.name === wanted);
            resolve(
              (record?.evaluations ?? [])
                .filter((e) => e.role === 'glods')
                .map((e) => ({ id: e.id, x: e.x, f: e.f }))
                .sort((a, b) => a.id - b.id),
            );
          };
        };
      }),
    name,
  );
}

describe('a shared link of a finished run', () => {
  it('restores the same study and results in a fresh browser without computing anything', async () => {
    const { page, problems } = await browser.open('#' + encodeStudy(study));
    const original = await exported(page);
    await page.waitForSelector('#run-start:not([disabled])');
    await page.fill('#run-budget', '8');
    await page.fill('#run-workers', '2');
    await page.click('#run-start');
    await page.waitForSelector('#run[data-status="finished"]', { timeout: 60_000 });
    await page.waitForSelector('#results[data-evaluations="9"]');
    // The results card draws at most twice a second: let the last drawing land.
    await page.waitForTimeout(700);
    const ran = await printed(page);
    const bestFact = await page.textContent('#run-facts dd[data-fact="Best f"]');
    const referenceFact = await page.textContent('#run-facts dd[data-fact="Reference run"]');

    await page.context().grantPermissions(['clipboard-read', 'clipboard-write'], { origin: browser.base() });
    await page.click('#share');
    await page.waitForFunction(() => document.getElementById('status')!.textContent!.includes('with 9 evaluations'));
    expect(await page.textContent('#status')).toBe('Share link copied to the clipboard with 9 evaluations');
    expect(ran.minima).toMatch(/^Local minima found \(GLODS active points\)/);
    const copied = await page.evaluate(() => navigator.clipboard.readText());
    expect(copied, 'the link in the box under the button').toBe(await page.inputValue('#share-url'));
    expect(new URL(copied).hash.startsWith('#' + RESULTS_LINK_PREFIX)).toBe(true);

    const fresh = await browser.openFresh(copied);
    const other = fresh.page;
    try {
      await other.waitForSelector('#results[data-evaluations="9"]', { timeout: 20_000 });
      await other.waitForTimeout(700);
      expect(await other.getAttribute('body', 'data-state')).toBe('ready');
      expect(await other.textContent('#status')).toContain('9 evaluations from the link — the run can be resumed');
      // The same study, byte for byte as exported.
      expect(await exported(other)).toBe(original);
      // The same results, as printed.
      const shared = await printed(other);
      expect(shared).toEqual(ran);
      expect(ran.evaluations).toBe('9');
      // The results' best f is the run card's: the same point, the same 4 significant digits
      // (the run card prints "154.0 (#3)", the results "best f = 154 (evaluation 4)": ids from 1).
      // The card's "Best f" is GLODS's best; the results rank the reference run too, and when
      // it is the lowest they name it, with the f of the card's "Reference run" row.
      const card = /^(-?\d+(?:\.\d+)?) \(#(\d+)\)/.exec(bestFact ?? '');
      const heading = /best f = (-?\d+(?:\.\d+)?) \((?:evaluation (\d+)|(reference run) \(original design\))\)\.$/.exec((ran.heading as string | null) ?? '');
      expect(card, `run card: ${bestFact}`).not.toBeNull();
      expect(heading, `results heading: ${ran.heading as string}`).not.toBeNull();
      if (heading![3]) {
        const reference = /f = (-?\d+(?:\.\d+)?) /.exec(referenceFact ?? '');
        expect(reference, `run card: ${referenceFact}`).not.toBeNull();
        expect(Number(heading![1]), `best f: results ${heading![1]}, reference run ${reference![1]}`).toBe(Number(reference![1]));
        expect(Number(card![1])).toBeGreaterThanOrEqual(Number(heading![1]));
      } else {
        expect(Number(heading![1]), `best f: results ${heading![1]}, run card ${card![1]}`).toBe(Number(card![1]));
        expect(Number(heading![2])).toBe(Number(card![2]) + 1);
      }
      // Not a comparison of empty views: the list names all 9, the facts give x, f, DP, P and V.
      expect(ran.list as string[]).toHaveLength(9);
      expect((ran.facts as string[][]).map(([term]) => term)).toEqual(expect.arrayContaining(['f(x)', 'DP', 'penalty P', 'speed V', 'NCA']));
      expect(ran.table8).toMatch(/Initial.*Optimal.*Original/s);
      expect(ran.heading).toContain('budget of 8');
      expect(shared.cvRows as string[]).toHaveLength(16);
      for (const plot of ['#results-cost', '#results-scatter', '#results-design']) {
        const drawn = await ink(other, plot);
        expect(drawn.width, `${plot} canvas width`).toBeGreaterThan(200);
        expect(drawn.inked, `${plot}: inked pixels`).toBeGreaterThan(1500);
      }
      // Nothing was computed: no evaluation launched, no pool worker started, no task run.
      expect(await other.evaluate(() => ({ ...document.getElementById('run')!.dataset }))).toMatchObject({
        phase: 'finished',
        status: 'finished',
        launched: '0',
        busy: '0',
        poolBusy: '0',
      });
      const pool = await other.evaluate(
        () => (window as unknown as { __railopt: { pool(): { busy: number; queued: number; states: { done: number; generation: number }[] } } }).__railopt.pool(),
      );
      expect(pool.busy + pool.queued).toBe(0);
      expect(pool.states.map((s) => [s.done, s.generation])).toEqual(pool.states.map(() => [0, 1]));
      expect(other.workers().map((w) => w.url()), 'only the page\'s own solver worker').toHaveLength(1);
      await other.locator('#results').screenshot({ path: path.join(SHOTS, 'results-from-link.png') });
      // The shared run goes on where the original does: budget 10 on both, Resume.
      const more = async (p: Page) => {
        await p.fill('#run-budget', '10');
        await p.click('#run-resume');
        await p.waitForSelector('#run[data-status="finished"][data-done="10"]', { timeout: 40_000 });
        return glodsEvaluations(p, 'e2e: shared run');
      };
      const [goneOn, sharedGoneOn] = [await more(page), await more(other)];
      expect(goneOn.map((e) => e.id)).toEqual([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
      expect(sharedGoneOn.slice(8)).toEqual(goneOn.slice(8));
      expect([...problems, ...fresh.problems]).toEqual([]);
    } finally {
      await fresh.close();
      await page.close();
    }
  }, 120_000);
});
