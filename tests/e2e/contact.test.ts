// End-to-end test of the "Wheel–rail contact" view in the built page (dist/) in headless Debian
// Chromium: the wheelset drawing (SVG) and the Δr(y) plot (uPlot canvas) are drawn for the
// default study; moving the shift to +8 mm (slider and typed) puts the left flange in contact
// (the paper's S1002/54E1 pair has ≈ 7 mm flangeway clearance); a bad value in the shift or
// amplitude field shows its message beside the field and leaves the drawing alone; no console or
// worker errors. Screenshots (laptop and phone widths) go to test-results/.

import path from 'node:path';
import type { Page } from 'playwright-core';
import { describe, expect, it } from 'vitest';
import { SHOTS, ink, useBrowser } from './harness';

const browser = useBrowser();

/** Opens the page and waits until the contact view has drawn for the default study. */
async function open(): Promise<{ page: Page; problems: string[] }> {
  const opened = await browser.open();
  await opened.page.waitForSelector('body[data-contact-shift="0"] #contact-drawing svg.zoom-left', { timeout: 30_000 });
  await opened.page.waitForSelector('#plot-conicity canvas', { timeout: 30_000 });
  return opened;
}

/** What the drawing holds: profile shapes with many points, and the contact markers. */
async function drawing(page: Page): Promise<{ panels: number; shapes: number; points: number; touching: string[]; open: string[] }> {
  return page.evaluate(() => {
    const root = document.getElementById('contact-drawing')!;
    const shapes = [...root.querySelectorAll('polygon')];
    const classes = (selector: string) => [...root.querySelectorAll('svg.zoom-left g.contact-point, svg.zoom-right g.contact-point')]
      .filter((g) => g.matches(selector))
      .map((g) => `${g.closest('svg')!.classList.contains('zoom-left') ? 'left' : 'right'}-${g.classList.contains('tread') ? 'tread' : 'flange'}`);
    return {
      panels: root.querySelectorAll('svg').length,
      shapes: shapes.length,
      points: Math.min(...shapes.map((p) => p.points.numberOfItems)),
      touching: classes('.in-contact'),
      open: classes(':not(.in-contact)'),
    };
  });
}

async function row(page: Page, point: string): Promise<string> {
  return (await page.textContent(`#contact-table tr[data-point="${point}"]`)) ?? '';
}

describe('the wheel–rail contact view', () => {
  it('draws the wheelset and Δr(y), follows the shift to flange contact, and flags bad values', async () => {
    const { page, problems } = await open();

    // Centred: three panels (overview, two zooms), wheels and rails drawn from the profiles,
    // both treads touching.
    const centred = await drawing(page);
    expect(centred.panels, 'SVG panels').toBe(3);
    expect(centred.shapes, 'wheel and rail shapes (2 + 2 overview, 2 + 2 zooms)').toBe(8);
    expect(centred.points, 'fewest points in a drawn profile').toBeGreaterThan(100);
    expect(centred.touching.sort()).toEqual(['left-tread', 'right-tread']);
    expect(await row(page, 'left-tread')).toContain('in contact');
    const plot = await ink(page, '#plot-conicity');
    expect(plot.width, 'Δr plot canvas width').toBeGreaterThan(200);
    expect(plot.inked, 'Δr plot inked pixels').toBeGreaterThan(2000);
    expect(plot.colours, 'Δr plot colours').toBeGreaterThan(3);
    const conicity = (await page.textContent('#conicity')) ?? '';
    expect(conicity).toMatch(/at 3 mm amplitude: γe = 0\.\d{4}/);
    await page.screenshot({ path: path.join(SHOTS, 'contact-laptop-0mm.png'), fullPage: true });

    // The slider to +8 mm: the left flange touches, the right wheel stays on its tread.
    await page.evaluate(() => {
      const slider = document.getElementById('shift-range') as HTMLInputElement;
      slider.value = '8';
      slider.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await page.waitForSelector('body[data-contact-shift="8"]');
    expect(await page.inputValue('#shift')).toBe('8');
    const flange = await drawing(page);
    expect(flange.touching.sort()).toEqual(['left-flange', 'right-tread']);
    expect(await row(page, 'left-flange')).toContain('in contact');
    expect(await row(page, 'right-flange')).not.toContain('in contact');
    await (await page.$('#contact-view'))!.screenshot({ path: path.join(SHOTS, 'contact-laptop-8mm.png') });

    // Typed −8 mm: mirrored.
    await page.fill('#shift', '-8');
    await page.waitForSelector('body[data-contact-shift="-8"]');
    expect((await drawing(page)).touching.sort()).toEqual(['left-tread', 'right-flange']);

    // Bad values: the message beside the field, the field marked, the drawing left at −8 mm.
    await page.fill('#shift', '20');
    await page.waitForSelector('#shift-error:not([hidden])');
    expect(await page.textContent('#shift-error')).toBe('lateral shift: 20 mm is outside [-15, 15] mm');
    expect(await page.getAttribute('#shift', 'aria-invalid')).toBe('true');
    await (await page.$('#contact-view .contact-controls'))!.screenshot({ path: path.join(SHOTS, 'contact-bad-shift.png') });
    await page.fill('#shift', '4x');
    expect(await page.textContent('#shift-error')).toBe('lateral shift: "4x" is not a number');
    expect(await page.getAttribute('body', 'data-contact-shift')).toBe('-8');
    await page.fill('#shift', '3');
    await page.waitForSelector('body[data-contact-shift="3"]');
    expect(await page.isHidden('#shift-error')).toBe(true);
    await page.fill('#amplitude', '0');
    expect(await page.textContent('#amplitude-error')).toBe('amplitude: 0 mm is outside (0, 15] mm');
    await page.fill('#amplitude', '2');
    await page.waitForFunction(() => document.getElementById('conicity')?.textContent?.includes('at 2 mm amplitude'));

    // Phone width: the zooms stack and stay inside the card.
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(400);
    const overflow = await page.evaluate(() => {
      const card = document.getElementById('contact-view')!.getBoundingClientRect();
      return [...document.querySelectorAll('#contact-drawing svg')].map((svg) => svg.getBoundingClientRect().right - card.right);
    });
    for (const o of overflow) expect(o, 'SVG panel sticks out of the card by (px)').toBeLessThanOrEqual(0);
    await (await page.$('#contact-view'))!.screenshot({ path: path.join(SHOTS, 'contact-phone.png') });

    expect(problems).toEqual([]);
    await page.close();
  });
});
