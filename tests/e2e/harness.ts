// The shared harness of the browser end-to-end tests: the built dist/ served on 127.0.0.1 (a
// free port), one persistent headless Debian Chromium context driven by playwright-core (with the
// flags this machine needs: no background networking, a fresh profile), pages opened with every
// console, page, worker-console and failed-request error collected, and a canvas "ink" probe to
// tell a drawn plot from an empty one. `openFresh` opens a URL in a context of its own (another
// fresh profile: empty IndexedDB, no service worker), as a colleague opening a copied link would.

import { mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import type { Server } from 'node:http';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { chromium, type BrowserContext, type Page } from 'playwright-core';
import { afterAll, beforeAll } from 'vitest';
import { serveStatic } from '../../scripts/serve.mjs';

const ROOT = path.resolve(import.meta.dirname, '../..');
/** Where screenshots go. */
export const SHOTS = path.join(ROOT, 'test-results');
const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

export interface Opened {
  page: Page;
  /** Console errors, uncaught exceptions and worker errors seen so far. */
  problems: string[];
}

export interface Browser {
  /** Opens the page at `fragment` and waits until it is ready (or has failed to start). */
  open(fragment?: string): Promise<Opened>;
  /**
   * Opens `url` (a URL of the served site, e.g. a copied link) in a new browser context with a
   * profile of its own, and waits until the page is ready; `close` ends that context.
   */
  openFresh(url: string): Promise<Opened & { close(): Promise<void> }>;
  /** The address the site is served at, e.g. http://127.0.0.1:41234/. */
  base(): string;
}

/** Registers the suite's beforeAll/afterAll that serve dist/ and start Chromium. */
export function useBrowser(options: { acceptDownloads?: boolean } = {}): Browser {
  let server: Server | undefined;
  let base = '';
  let context: BrowserContext | undefined;
  const profiles: string[] = [];
  const contexts: BrowserContext[] = [];

  async function launch(): Promise<BrowserContext> {
    const profile = mkdtempSync(path.join(tmpdir(), 'railopt-chromium-'));
    profiles.push(profile);
    const launched = await chromium.launchPersistentContext(profile, {
      executablePath: '/usr/bin/chromium',
      headless: true,
      args: CHROMIUM_ARGS,
      acceptDownloads: options.acceptDownloads ?? false,
      viewport: { width: 1280, height: 900 },
    });
    contexts.push(launched);
    return launched;
  }

  beforeAll(async () => {
    ({ server, url: base } = (await serveStatic(path.join(ROOT, 'dist'), 0)) as { server: Server; url: string });
    context = await launch();
    mkdirSync(SHOTS, { recursive: true });
  });

  afterAll(async () => {
    for (const launched of contexts) await launched.close().catch(() => undefined);
    await new Promise((resolve) => (server ? server.close(resolve) : resolve(undefined)));
    for (const profile of profiles) rmSync(profile, { recursive: true, force: true });
  });

  async function openIn(target: BrowserContext, url: string): Promise<Opened> {
    const page = await target.newPage();
    const problems: string[] = [];
    page.on('console', (message) => {
      if (message.type() === 'error') problems.push(`console: ${message.text()}`);
    });
    page.on('pageerror', (error) => problems.push(`page: ${error.message}`));
    page.on('worker', (worker) =>
      worker.on('console', (message) => {
        if (message.type() === 'error') problems.push(`worker console: ${message.text()}`);
      }),
    );
    page.on('requestfailed', (request) => problems.push(`request failed: ${request.url()}`));
    await page.goto(url);
    await page.waitForSelector('body[data-state="ready"], body[data-state="failed"]', { timeout: 45_000 });
    return { page, problems };
  }

  return {
    async open(fragment = '') {
      if (!context) throw new Error('the browser is not started: call open() inside a test or hook');
      return openIn(context, base + fragment);
    },
    async openFresh(url: string) {
      if (!url.startsWith(base)) throw new Error(`${url} is not an address of the served site ${base}`);
      const fresh = await launch();
      const opened = await openIn(fresh, url);
      return { ...opened, close: () => fresh.close() };
    },
    base: () => base,
  };
}

/** Inked pixels and distinct colours of the canvas inside `container`. */
export async function ink(page: Page, container: string): Promise<{ width: number; inked: number; colours: number }> {
  return page.evaluate((selector) => {
    const canvas = document.querySelector<HTMLCanvasElement>(`${selector} canvas`);
    if (!canvas) return { width: 0, inked: 0, colours: 0 };
    const { data } = canvas.getContext('2d')!.getImageData(0, 0, canvas.width, canvas.height);
    let inked = 0;
    const colours = new Set<number>();
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3]! > 0) {
        inked += 1;
        colours.add((data[i]! << 16) | (data[i + 1]! << 8) | data[i + 2]!);
      }
    }
    return { width: canvas.width, inked, colours: colours.size };
  }, container);
}
