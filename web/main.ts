// The first page: loads the solver into a module worker, shows the default study (or the one in
// the URL fragment) as a summary with the track plots, and imports, exports and shares studies.
//
// The wasm is compiled once here (WebAssembly.compileStreaming) and the compiled module is handed
// to the page's solver worker and to the page's one WorkerPool (web/pool.ts), so every worker
// shares one compilation. The one pool runs the study run's design points (group "study run"),
// the preliminary studies' cases (group "studies: <kind>"), the time histories (group "time
// histories") and the Stability card's speeds (group "stability"), so the worker count of the run card is what the page uses of the machine; each
// cancels only its own group. Every study goes through the worker's check_study (what the page
// can show, web/study-limits.ts, then the solver's validate_study) before it is shown; a study
// that does not pass, or a link that cannot be read, leaves the study on screen in place and says
// what is wrong. A link is opened in a worker of its own with a time limit (web/link-open.ts):
// decoding, checks and the first track run there, never in the main thread.

import wasmUrl from '../worker/pkg/railopt_bg.wasm?url';
import type { FieldError } from '../worker/protocol';
import { prettyJson } from './json-text';
import { drawTrackPlots, plotStep, type Plots } from './plots';
import { MAX_LINK_CHARS, currentResults as resultsToShare, encodeShare, encodeStudy, lastSharedResults, onSharedResults, provideResults, publishSharedResults, sharedRecord } from './share';
import { downloadBlob } from './download';
import { openLinkInWorker } from './link-open';
import { replaySharedState } from './share-replay';
import { StudyEditor } from './editor';
import { registerServiceWorker } from './sw-register';
import { SolverClient, SolverError } from './solver';
import { renderSummary } from './summary';
import { ContactView } from './contact';
import { RunView } from './run-view';
import { onRecordChange, onRecordCleared } from './study-run';
import { WorkerPool } from './pool';
import type { StudyRecord } from './records';
import { ResultsView } from './results';
import { channelsSimulator } from './time-histories';
import { StudiesView } from './studies';
import { StabilityView } from './stability/view';

type Source = 'default' | 'link' | 'file' | 'scenario' | 'editor';

interface Shown {
  text: string;
  name: string;
  source: Source;
}

function byId<T extends HTMLElement>(id: string): T {
  const node = document.getElementById(id);
  if (!node) throw new Error(`page is missing #${id}`);
  return node as T;
}

const ui = {
  status: byId<HTMLParagraphElement>('status'),
  message: byId<HTMLDivElement>('message'),
  summary: byId<HTMLDivElement>('summary'),
  geometry: byId<HTMLDivElement>('plot-geometry'),
  irregularities: byId<HTMLDivElement>('plot-irregularities'),
  scenario: byId<HTMLSelectElement>('scenario'),
  importInput: byId<HTMLInputElement>('import'),
  exportButton: byId<HTMLButtonElement>('export'),
  shareButton: byId<HTMLButtonElement>('share'),
  shareUrl: byId<HTMLInputElement>('share-url'),
  version: byId<HTMLSpanElement>('version'),
};

let solver: SolverClient;
let defaultStudy = '';
let shown: Shown | null = null;
let plots: Plots | null = null;
let contact: ContactView | null = null;
let editor: StudyEditor | null = null;
let run: RunView | null = null;
let results: ResultsView | null = null;
let pendingResults: StudyRecord | null = null;
let poolInUse: WorkerPool | null = null;
let solverModule: WebAssembly.Module | null = null;

/**
 * Shows a study's results (web/results.ts): the study run calls it after every evaluation
 * (web/study-run.ts onRecordChange), and so does an opened results link (web/share.ts
 * onSharedResults); clearResults for a study without a run (onRecordCleared); currentResults
 * is what a share link can carry (provideResults).
 */
export function showResults(record: StudyRecord): void {
  if (results) results.update(record);
  else pendingResults = record;
}

/** The record the results card shows, or null. */
export function currentResults(): StudyRecord | null {
  return results?.current ?? pendingResults;
}

/** Empties the results card (the study on screen has no run). */
export function clearResults(): void {
  pendingResults = null;
  results?.clear();
}

/** The pool group of the time histories. */
const TIME_HISTORIES_GROUP = 'time histories';

/** The results card and the time-histories card; time histories run in the page's pool. */
function startResults(pool: WorkerPool): void {
  const simulateChannels = channelsSimulator(
    (method, params) => solver.call(method, params),
    (params, onProgress) => pool.run('simulate_channels', params, { label: 'time histories', group: TIME_HISTORIES_GROUP, onProgress }),
  );
  const view = new ResultsView(byId('results'), { simulateChannels, timeHistories: byId('time-histories'), onStability: (target) => stability?.open(target), glods: () => run?.glodsApi ?? null });
  const asItStands = byId<HTMLButtonElement>('th-study');
  asItStands.addEventListener(
    'click',
    guarded(async () => {
      if (shown) await view.timeHistories.show({ title: `"${shown.name}" as it stands`, name: shown.name, study: shown.text, x: null });
    }),
  );
  view.timeHistories.onBusy((busy) => (asItStands.disabled = busy));
  asItStands.disabled = false;
  results = view;
  if (pendingResults) view.update(pendingResults);
}
let studies: StudiesView | null = null;
let stability: StabilityView | null = null;

function setState(state: 'loading' | 'ready' | 'failed'): void {
  document.body.dataset.state = state;
}

function clearMessage(): void {
  ui.message.hidden = true;
  ui.message.replaceChildren();
}

/** Shows a problem the user can act on: a heading line and, optionally, field errors. */
function showMessage(text: string, errors: FieldError[] = []): void {
  const p = document.createElement('p');
  p.textContent = text;
  ui.message.replaceChildren(p);
  if (errors.length > 0) {
    const list = document.createElement('ul');
    for (const error of errors.slice(0, 50)) {
      const item = document.createElement('li');
      const path = document.createElement('code');
      path.textContent = error.path || '(document)';
      item.append(path, `: ${error.message}`);
      list.append(item);
    }
    if (errors.length > 50) {
      const more = document.createElement('li');
      more.textContent = `… and ${errors.length - 50} more`;
      list.append(more);
    }
    ui.message.append(list);
  }
  ui.message.hidden = false;
}

function studyName(text: string): string {
  try {
    const name = (JSON.parse(text) as { name?: unknown }).name;
    return typeof name === 'string' && name ? name : 'study';
  } catch {
    return 'study';
  }
}

/** Checks `text` in the worker (what the page can show, then the solver's validation); the errors, or []. */
async function validate(text: string): Promise<FieldError[]> {
  return solver.call('check_study', { study: text });
}

/** Computes the track and draws the summary and both plots for a study that validated. */
async function show(text: string, source: Source): Promise<void> {
  ui.status.textContent = 'Computing the track…';
  const summary = await solver.call('track_summary', { study: text });
  const samples = await solver.call('track_samples', { study: text, step_m: plotStep(summary.length_m) });
  plots?.destroy();
  ui.summary.replaceChildren(renderSummary(JSON.parse(text), summary));
  plots = drawTrackPlots(ui.geometry, ui.irregularities, samples, summary);
  shown = { text, name: studyName(text), source };
  await contact?.setStudy(text);
  editor?.load(text);
  await run?.setStudy(text);
  studies?.setStudy(text);
  stability?.setStudy(text);
  ui.status.textContent = `${shown.name}: ${samples.s_m.length} track samples every ${plotStep(summary.length_m)} m`;
  ui.shareUrl.hidden = true;
  // Tells observers (and the browser tests) that a new study is on screen.
  document.body.dataset.shown = String(Number(document.body.dataset.shown ?? '0') + 1);
  setState('ready');
}

/** Replaces the URL fragment without adding a history entry or firing hashchange. */
function setFragment(fragment: string): void {
  const url = new URL(window.location.href);
  url.hash = fragment;
  window.history.replaceState(null, '', url);
}

/**
 * Shows a candidate study (from a link, a file or a scenario) if it validates; otherwise keeps
 * the study on screen and lists the errors. Returns whether it was adopted.
 */
async function adopt(text: string, source: Source, what: string): Promise<boolean> {
  const errors = await validate(text);
  if (errors.length > 0) {
    const keep = shown ? `"${shown.name}" stays on screen` : 'the default study is shown instead';
    showMessage(`The ${what} is not a valid study (${errors.length} error${errors.length > 1 ? 's' : ''}); ${keep}.`, errors);
    return false;
  }
  clearMessage();
  await show(text, source);
  return true;
}

/** The page's worker script, for a worker of its own (`name` shows in the browser's tools). */
function startWorker(name: string): Worker {
  return new Worker(new URL('../worker/worker.ts', import.meta.url), { type: 'module', name });
}

/**
 * Opens the study in the URL fragment. Everything that depends on the link's size (decoding,
 * validation, the track) runs first in a worker of its own with a time limit (web/link-open.ts);
 * a link that is damaged, foreign, invalid, too large for the page, needs a measured file, or
 * takes too long leaves the default study on screen with the reason.
 */
async function openFragment(fragment: string): Promise<void> {
  ui.status.textContent = 'Opening the shared study…';
  const opened = await openLinkInWorker(fragment, () => startWorker('link'), solverModule!);
  const fallBack = async (why: string, errors: FieldError[] = []) => {
    showMessage(`This study link cannot be opened: ${why}. The default study is shown instead.`, errors);
    await show(defaultStudy, 'default');
  };
  if (!opened.ok) {
    await fallBack(opened.message, opened.errors);
    return;
  }
  const { link } = opened;
  clearMessage();
  try {
    await show(link.study, 'link');
  } catch (error) {
    await fallBack(error instanceof Error ? error.message : String(error));
    return;
  }
  if (opened.evaluationsProblem) {
    showMessage(`The evaluations in this link cannot be shown: ${opened.evaluationsProblem}. The study is shown without them.`);
    return;
  }
  if (link.evaluations) {
    // The evaluations go to the results view as they are: nothing is recomputed. The GLODS state
    // is rebuilt by replay when the link carries the run's configuration and exact values.
    const replay = run ? replaySharedState(run.glodsApi, link) : { state: null, message: null };
    const record = sharedRecord(link, opened.design, Date.now(), replay.state);
    publishSharedResults(record);
    const count = `${link.evaluations.length} evaluation${link.evaluations.length === 1 ? '' : 's'} from the link`;
    ui.status.textContent = `${shown?.name ?? 'study'}: ${count}`;
    if (replay.message) {
      showMessage(`The run in this link cannot be resumed: ${replay.message}.`);
    } else if (replay.state && run) {
      const adopted = await run.adoptShared(record);
      ui.status.textContent = `${shown?.name ?? 'study'}: ${count}${adopted ? ' — the run can be resumed' : ' — this browser already holds a run of this study, which is kept'}`;
    }
  }
}

/** A fragment that names an element of the page (a nav link such as #editor), not a study link. */
function isAnchor(fragment: string): boolean {
  const id = fragment.replace(/^#/, '');
  return id !== '' && document.getElementById(id) !== null;
}

function download(name: string, text: string): void {
  downloadBlob(`${name.replace(/[^\w.-]+/g, '_') || 'study'}.json`, new Blob([text], { type: 'application/json' }));
}

/** Runs a user action, turning an unexpected failure into a visible message and a console error. */
function guarded(action: () => Promise<void>): () => void {
  return () => {
    action().catch((error: unknown) => {
      console.error(error);
      showMessage(error instanceof Error ? error.message : String(error));
    });
  };
}

function wireControls(): void {
  ui.scenario.addEventListener(
    'change',
    guarded(async () => {
      const name = ui.scenario.value;
      const variant = name.startsWith('variant:') ? name.slice('variant:'.length) : null;
      const text = variant
        ? await solver.call('variant_study', { name: variant })
        : name
          ? await solver.call('scenario_study', { name })
          : defaultStudy;
      const what = variant ? `study variant ${variant}` : `scenario ${name}`;
      if (await adopt(text, name ? 'scenario' : 'default', what)) setFragment('');
    }),
  );
  ui.importInput.addEventListener(
    'change',
    guarded(async () => {
      const file = ui.importInput.files?.[0];
      ui.importInput.value = '';
      if (!file) return;
      const text = await file.text();
      if (await adopt(text, 'file', `file ${file.name}`)) setFragment(encodeStudy(text));
    }),
  );
  ui.exportButton.addEventListener('click', () => {
    if (shown) download(shown.name, prettyJson(shown.text) + '\n');
  });
  ui.shareButton.addEventListener(
    'click',
    guarded(async () => {
      if (!shown) return;
      const link = encodeShare(shown.text, resultsToShare());
      setFragment(link.fragment);
      ui.shareUrl.value = window.location.href;
      ui.shareUrl.hidden = false;
      ui.shareUrl.select();
      try {
        await navigator.clipboard.writeText(window.location.href);
        ui.status.textContent = 'Share link copied to the clipboard';
      } catch {
        ui.status.textContent = 'Share link in the box below (copy it from there)';
      }
      if (link.evaluations > 0) ui.status.textContent += ` with ${link.evaluations} evaluations`;
      if (link.dropped) {
        ui.status.textContent += ` — the study only: with the evaluations it would be ${link.fullLength} characters, over the ${MAX_LINK_CHARS} a link may have`;
      }
    }),
  );
  window.addEventListener(
    'hashchange',
    guarded(async () => {
      const fragment = window.location.hash;
      if (fragment.length > 1 && !isAnchor(fragment)) await openFragment(fragment);
    }),
  );
  // Nav links scroll to their card without replacing the study link in the URL.
  document.addEventListener('click', (event) => {
    const link = (event.target as Element | null)?.closest?.('a[href^="#"]') as HTMLAnchorElement | null;
    if (!link || !isAnchor(link.hash)) return;
    event.preventDefault();
    document.getElementById(link.hash.slice(1))?.scrollIntoView({ block: 'start' });
  });
  for (const control of [ui.scenario, ui.importInput, ui.exportButton, ui.shareButton]) control.disabled = false;
}

async function compileSolver(): Promise<WebAssembly.Module> {
  const response = await fetch(wasmUrl);
  if (!response.ok) throw new Error(`could not fetch the solver (${wasmUrl}: HTTP ${response.status})`);
  if (response.headers.get('content-type')?.startsWith('application/wasm')) {
    return WebAssembly.compileStreaming(response);
  }
  // Static hosts that do not know .wasm: compile from the bytes instead.
  return WebAssembly.compile(await response.arrayBuffer());
}

async function boot(): Promise<void> {
  const module = await compileSolver();
  solverModule = module;
  const worker = startWorker('solver');
  const started = await SolverClient.start(worker, module);
  solver = started.client;
  ui.version.textContent = `railopt solver ${started.version}`;
  defaultStudy = await solver.call('default_study', {});
  contact = new ContactView(() => solver, {
    shift: byId('shift'),
    slider: byId('shift-range'),
    shiftError: byId('shift-error'),
    amplitude: byId('amplitude'),
    amplitudeError: byId('amplitude-error'),
    drawing: byId('contact-drawing'),
    table: byId('contact-table'),
    plot: byId('plot-conicity'),
    conicity: byId('conicity'),
    problem: byId('contact-problem'),
  });
  editor = new StudyEditor(byId('editor-form'), {
    validate,
    apply: async (text) => {
      if (!(await adopt(text, 'editor', 'edited study'))) return false;
      setFragment(encodeStudy(text));
      return true;
    },
  });
  // The page's one worker pool (workers start with their first task), sized by the run card.
  const pool = new WorkerPool(() => startWorker('pool'), module, WorkerPool.defaultSize());
  poolInUse = pool;
  run = await RunView.create(module, byId('run'), pool);
  studies = new StudiesView(byId('studies-view'), { pool, solver: () => solver });
  stability = new StabilityView(byId('stability-view'), { pool, solver: () => solver });
  wireControls();
  startResults(pool);
  // The results card follows the study run, and an opened results link; the share button carries
  // what the card shows.
  onRecordChange(showResults);
  onRecordCleared(clearResults);
  onSharedResults(showResults);
  provideResults(currentResults);
  const fragment = window.location.hash;
  if (fragment.length > 1 && !isAnchor(fragment)) await openFragment(fragment);
  else await show(defaultStudy, 'default');
}

/** Browser-test hook: the shared results that arrived, and a way to give the share button results. */
const hooks = window as unknown as { __railopt?: Record<string, unknown> };
hooks.__railopt = Object.assign(hooks.__railopt ?? {}, {
  sharedResults: () => lastSharedResults(),
  /** The page's pool: its size, the tasks queued, and per worker what it does and has done. */
  pool: () => (poolInUse ? { size: poolInUse.size, busy: poolInUse.busy, queued: poolInUse.queued, states: poolInUse.states() } : null),
  provideResults: (record: StudyRecord | null) => provideResults(() => record),
});

registerServiceWorker(() => {
  ui.status.textContent = 'A newer build of railopt is installed: reload the page to use it';
});

boot().catch((error: unknown) => {
  console.error(error);
  const where = error instanceof SolverError ? `the solver (${error.method})` : 'the page';
  showMessage(`railopt could not start: ${where} failed: ${error instanceof Error ? error.message : String(error)}`);
  ui.status.textContent = 'Failed to start';
  setState('failed');
});
