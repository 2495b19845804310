// Opens a study link off the main thread: a worker of its own (the page's worker script, started
// for this link alone) decodes, checks and validates it and builds its track (worker/open-link.ts);
// the main thread only waits. When the worker has not answered within LINK_OPEN_TIMEOUT_MS it is
// terminated and the link counts as one that cannot be opened, so no link — however large or
// slow to validate — keeps the page from showing the default study. The worker is always
// terminated at the end; the page's solver worker is never involved, so it stays free.

import type { OpenedLink } from '../worker/open-link';
import { MAX_FRAGMENT_CHARS } from './share';
import { SolverClient, type WorkerPort } from './solver';

/** How long a link may take to open (decode, validate, build its track) before it is given up. */
export const LINK_OPEN_TIMEOUT_MS = 5_000;

function messageOf(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

/**
 * The outcome of opening `fragment` in a fresh worker from `startWorker` (instantiating
 * `module` there first), or `{ ok: false }` after `timeoutMs`. Never rejects.
 */
export async function openLinkInWorker(
  fragment: string,
  startWorker: () => WorkerPort,
  module: WebAssembly.Module,
  timeoutMs = LINK_OPEN_TIMEOUT_MS,
): Promise<OpenedLink> {
  if (fragment.length > MAX_FRAGMENT_CHARS + 1) {
    return { ok: false, message: `the link is longer than ${MAX_FRAGMENT_CHARS} characters`, errors: [] };
  }
  let client: SolverClient;
  try {
    client = new SolverClient(startWorker());
  } catch (error) {
    return { ok: false, message: `no worker could be started to open it (${messageOf(error)})`, errors: [] };
  }
  let timer: ReturnType<typeof setTimeout> | undefined;
  const timeout = new Promise<OpenedLink>((resolve) => {
    timer = setTimeout(
      () => resolve({ ok: false, message: `opening it took longer than ${timeoutMs / 1000} s, so it was stopped`, errors: [] }),
      timeoutMs,
    );
  });
  const opening = (async (): Promise<OpenedLink> => {
    await client.call('init', { module });
    return client.call('open_link', { fragment });
  })().catch((error: unknown): OpenedLink => ({ ok: false, message: `it could not be read (${messageOf(error)})`, errors: [] }));
  try {
    return await Promise.race([opening, timeout]);
  } finally {
    clearTimeout(timer);
    client.terminate();
  }
}
