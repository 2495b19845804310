// The "Running the study" card: the run's settings (budget, workers, poll batch),
// Start / Pause / Resume / Cancel, and the live progress of a StudyRun (web/study-run.ts): each
// worker's point and the share of the track it has simulated, evaluations done against the
// budget, evaluations per minute, the best f so far and its x, GLODS' active points, the points
// in flight, elapsed and estimated time left, and GLODS' finish message at the end.
//
// The study on screen is the one the card runs. Its stored run (IndexedDB, web/store.ts) is
// shown as soon as the study is: a run that was running when the page was closed or reloaded
// resumes by itself; a paused or cancelled one waits for Resume; a finished one is shown (and
// published to the result views) and can be started again, which replaces it. While a run is
// going, showing another study does not stop it: the card stays on the running study and takes
// the new one when the run is paused, cancelled or finished.
//
// The pool is the page's one WorkerPool (web/pool.ts), shared with the preliminary studies and
// the time histories: the card's worker count sizes it (`resize`, when a valid count is typed,
// when a stored run's count is shown, and at Start / Resume), the run's points go in under the
// StudyRun's group, and the worker list shows every worker of the pool, whatever it is doing
// (a preliminary study's case carries its study's name in its label).
//
// The card exposes its state to observers and the browser tests as data attributes of
// `section#run`: data-phase (StudyRun phase), data-status (stored status), data-done (GLODS
// evaluations recorded), data-busy (workers busy with this run's points), data-pool-busy
// (workers of the pool busy with anything), data-pool-size (workers of the pool), data-launched
// (evaluations sent this session), data-opened (GLODS evaluations stored when the run was opened
// from the store).

import type { WorkerPool } from './pool';
import type { StudyRecord } from './records';
import { IndexedDbStore, MemoryStore, type StudyStore } from './store';
import { StudyRun, loadGlodsApi, type GlodsApi, type RunPhase, type RunSettings, type RunStats } from './study-run';

interface Elements {
  root: HTMLElement;
  budget: HTMLInputElement;
  workers: HTMLInputElement;
  pollBatch: HTMLInputElement;
  budgetError: HTMLElement;
  workersError: HTMLElement;
  pollBatchError: HTMLElement;
  start: HTMLButtonElement;
  pause: HTMLButtonElement;
  resume: HTMLButtonElement;
  cancel: HTMLButtonElement;
  status: HTMLElement;
  facts: HTMLElement;
  slots: HTMLElement;
  problem: HTMLElement;
}

function within<T extends HTMLElement>(root: HTMLElement, id: string): T {
  const node = root.querySelector<T>(`#${id}`);
  if (!node) throw new Error(`the run card is missing #${id}`);
  return node;
}

/** "12 s", "3 min 05 s", "1 h 02 min". */
export function formatDuration(ms: number): string {
  const seconds = Math.max(0, Math.round(ms / 1000));
  if (seconds < 60) return `${seconds} s`;
  const minutes = Math.floor(seconds / 60);
  if (minutes < 60) return `${minutes} min ${String(seconds % 60).padStart(2, '0')} s`;
  return `${Math.floor(minutes / 60)} h ${String(minutes % 60).padStart(2, '0')} min`;
}

function formatValue(value: number): string {
  if (!Number.isFinite(value)) return String(value);
  return Math.abs(value) >= 1e4 || (Math.abs(value) < 1e-2 && value !== 0) ? value.toExponential(3) : value.toPrecision(4);
}

const PHASE_TEXT: Record<RunPhase, string> = {
  idle: 'Not started',
  running: 'Running',
  pausing: 'Pausing: waiting for the points in flight',
  paused: 'Paused',
  cancelled: 'Cancelled (the points in flight were dropped; Resume evaluates them again)',
  finished: 'Finished',
};

/** A whole number in [min, max] from a field, or the message to show next to it. */
function wholeNumber(input: HTMLInputElement, min: number, max: number): number | string {
  const text = input.value.trim();
  if (!/^\d+$/.test(text)) return `must be a whole number from ${min} to ${max}`;
  const value = Number(text);
  if (value < min || value > max) return `must be from ${min} to ${max}`;
  return value;
}

export class RunView {
  private readonly run: StudyRun;
  private study: string | null = null;
  /** A study shown while another one runs: taken when the run stops. */
  private waiting: string | null = null;
  private frame = 0;
  private ticker: ReturnType<typeof setInterval> | null = null;
  private storeNote: string | null = null;
  private actionProblem: string | null = null;

  private constructor(
    private readonly pool: WorkerPool,
    private readonly glods: GlodsApi,
    store: StudyStore,
    private readonly ui: Elements,
  ) {
    this.run = new StudyRun({ glods, store, pool: (workers) => this.poolOf(workers) });
    this.run.onChange(() => this.changed());
    pool.onChange(() => this.changed());
    this.wire();
    this.render();
  }

  /**
   * Loads GLODS into the page's thread (from the compiled `module`), opens the IndexedDB store
   * and wires the card `root`; the run evaluates on `pool`, the page's one pool, which the
   * card's worker count sizes.
   */
  static async create(module: WebAssembly.Module, root: HTMLElement, pool: WorkerPool): Promise<RunView> {
    const glods = await loadGlodsApi(module);
    let store: StudyStore;
    let note: string | null = null;
    try {
      store = await IndexedDbStore.open();
    } catch (error) {
      store = new MemoryStore();
      note = `Runs are not stored in this browser (${error instanceof Error ? error.message : String(error)}): a reload loses them.`;
    }
    const ui: Elements = {
      root,
      budget: within(root, 'run-budget'),
      workers: within(root, 'run-workers'),
      pollBatch: within(root, 'run-poll-batch'),
      budgetError: within(root, 'run-budget-error'),
      workersError: within(root, 'run-workers-error'),
      pollBatchError: within(root, 'run-poll-batch-error'),
      start: within(root, 'run-start'),
      pause: within(root, 'run-pause'),
      resume: within(root, 'run-resume'),
      cancel: within(root, 'run-cancel'),
      status: within(root, 'run-status'),
      facts: within(root, 'run-facts'),
      slots: within(root, 'run-slots'),
      problem: within(root, 'run-problem'),
    };
    const view = new RunView(pool, glods, store, ui);
    view.storeNote = note;
    ui.workers.value = String(pool.size);
    return view;
  }

  /** The StudyRun behind the card (its record and stats). */
  get controller(): StudyRun {
    return this.run;
  }

  /** The study now on screen: shows its stored run, resuming one that was interrupted mid-run. */
  async setStudy(text: string): Promise<void> {
    if (this.run.active) {
      this.waiting = text === this.study ? null : text;
      this.render();
      return;
    }
    this.waiting = null;
    this.study = text;
    this.actionProblem = null;
    try {
      const record = await this.run.open(text);
      this.fillSettings(text, record);
      if (record?.status === 'running') this.run.resume(this.settings()?.workers ?? record.workers);
    } catch (error) {
      this.fail(error);
    }
    this.render();
  }

  /** The page's main-thread GLODS (for rebuilding a shared run's state). */
  get glodsApi(): GlodsApi {
    return this.glods;
  }

  /**
   * Makes the shared run (its GLODS state rebuilt) this study's run when the browser holds none,
   * so Resume continues it. Returns whether it was adopted.
   */
  async adoptShared(record: StudyRecord): Promise<boolean> {
    if (this.run.active || this.study === null || this.study !== record.study) return false;
    try {
      const adopted = await this.run.adopt(record);
      if (adopted) this.fillSettings(record.study, this.run.current);
      this.render();
      return adopted;
    } catch (error) {
      this.fail(error);
      this.render();
      return false;
    }
  }

  // ---------------------------------------------------------------------------------------------

  private fillSettings(text: string, record: StudyRecord | null): void {
    let design = record?.design;
    if (!design) {
      try {
        design = this.glods.studyDesign(text);
      } catch {
        design = undefined; // the study's own message shows elsewhere; Start will report it
      }
    }
    const n = design?.variables.length ?? 4;
    this.ui.budget.value = String(record?.budget ?? design?.glods_config.budget ?? 100);
    this.ui.pollBatch.value = String(record?.poll_batch ?? 2 * n);
    if (record && record.status !== 'finished' && record.workers > 0) this.ui.workers.value = String(record.workers);
    this.sizePool();
  }

  /** Sizes the shared pool to the worker count in the field, when it is valid and no run is going. */
  private sizePool(): void {
    if (this.run.active) return;
    const workers = wholeNumber(this.ui.workers, 1, 64);
    if (typeof workers === 'number' && workers !== this.pool.size) this.pool.resize(workers);
  }

  /** The settings in the fields, or null (with the messages next to the fields). */
  private settings(): RunSettings | null {
    const checks: [HTMLInputElement, HTMLElement, number | string][] = [
      [this.ui.budget, this.ui.budgetError, wholeNumber(this.ui.budget, 1, 100_000)],
      [this.ui.workers, this.ui.workersError, wholeNumber(this.ui.workers, 1, 64)],
      [this.ui.pollBatch, this.ui.pollBatchError, wholeNumber(this.ui.pollBatch, 0, 1000)],
    ];
    let ok = true;
    for (const [input, error, value] of checks) {
      const message = typeof value === 'string' ? value : '';
      error.textContent = message;
      error.hidden = message === '';
      input.setAttribute('aria-invalid', String(message !== ''));
      if (message) ok = false;
    }
    if (!ok) return null;
    return { budget: checks[0]![2] as number, workers: checks[1]![2] as number, pollBatch: checks[2]![2] as number };
  }

  /** The shared pool, sized to the run's worker count (tasks in flight are not lost). */
  private poolOf(workers: number): WorkerPool {
    if (this.pool.size !== workers) this.pool.resize(workers);
    return this.pool;
  }

  private wire(): void {
    const act = (action: () => Promise<void> | void) => () => {
      this.actionProblem = null;
      Promise.resolve()
        .then(action)
        .catch((error: unknown) => this.fail(error))
        .finally(() => this.render());
    };
    this.ui.start.addEventListener(
      'click',
      act(async () => {
        const settings = this.settings();
        if (!settings || !this.study) return;
        await this.run.start(this.study, settings);
      }),
    );
    this.ui.pause.addEventListener('click', act(() => this.run.pause()));
    this.ui.resume.addEventListener(
      'click',
      act(() => {
        const settings = this.settings();
        if (settings) this.run.resume(settings.workers, settings.budget);
      }),
    );
    this.ui.cancel.addEventListener('click', act(() => this.run.cancel()));
    for (const input of [this.ui.budget, this.ui.workers, this.ui.pollBatch]) {
      input.addEventListener('input', () => {
        this.settings();
        if (input === this.ui.workers) this.sizePool();
        this.render();
      });
    }
    // Nav links scroll to their card without touching the URL fragment, which holds study links.
    for (const link of document.querySelectorAll<HTMLAnchorElement>('nav a[href^="#"]')) {
      link.addEventListener('click', (event) => {
        const target = document.getElementById(link.getAttribute('href')!.slice(1));
        if (!target) return;
        event.preventDefault();
        target.scrollIntoView({ behavior: 'smooth', block: 'start' });
      });
    }
  }

  private fail(error: unknown): void {
    console.warn(error);
    this.actionProblem = error instanceof Error ? error.message : String(error);
  }

  private changed(): void {
    if (!this.run.active && this.waiting !== null) {
      const next = this.waiting;
      this.waiting = null;
      void this.setStudy(next);
      return;
    }
    if (this.run.active && this.ticker === null) this.ticker = setInterval(() => this.changed(), 1000);
    if (!this.run.active && this.ticker !== null) {
      clearInterval(this.ticker);
      this.ticker = null;
    }
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.render();
    });
  }

  private render(): void {
    const stats = this.run.stats();
    const record = this.run.current;
    const { ui } = this;
    const active = this.run.active;
    // A finished run goes on when the budget field is raised above the run's budget.
    const budgetRaised = !!record && Number(ui.budget.value) > (record.budget ?? record.design.glods_config.budget);
    const resumable = !!record && !active && (record.status !== 'finished' || budgetRaised);
    ui.start.disabled = active || !this.study;
    ui.start.textContent = record && !active ? 'Start again (replaces this run)' : 'Start';
    ui.pause.disabled = stats.phase !== 'running';
    ui.resume.disabled = !(resumable || stats.phase === 'pausing');
    ui.cancel.disabled = !active;
    // A started run's poll batch is part of its GLODS state; its budget can change between sessions.
    ui.budget.disabled = active;
    ui.pollBatch.disabled = active;
    ui.workers.disabled = active;

    Object.assign(ui.root.dataset, {
      phase: stats.phase,
      status: record?.status ?? 'none',
      done: String(stats.done),
      busy: String(this.pool.busyIn(this.run.group)),
      poolBusy: String(this.pool.busy),
      poolSize: String(this.pool.size),
      launched: String(stats.launched),
      opened: String(stats.opened),
    });

    let status = record ? `${record.name}: ${PHASE_TEXT[stats.phase]}` : 'No run of this study yet: set the budget and workers, then Start.';
    if (record && stats.phase === 'paused' && record.status === 'paused') status += ' — Resume goes on where it stopped.';
    if (this.waiting !== null) status += ' The study on screen changed: it is taken when this run is paused, cancelled or finished.';
    ui.status.textContent = status;

    const problems = [stats.problem, this.actionProblem, this.storeNote].filter((p): p is string => !!p);
    ui.problem.hidden = problems.length === 0;
    ui.problem.textContent = problems.join(' ');

    this.renderFacts(stats, record);
    this.renderSlots();
  }

  private renderFacts(stats: RunStats, record: StudyRecord | null): void {
    const rows: [string, string][] = [];
    if (record) {
      const reference = record.evaluations.find((e) => e.role === 'reference');
      rows.push(['Evaluations', `${stats.done} / ${stats.budget}${stats.failed ? `, ${stats.failed} failed` : ''}${stats.derailed ? `, ${stats.derailed} derailed` : ''}`]);
      rows.push([
        'Reference run',
        !reference ? 'pending' : reference.failed ? `failed: ${reference.failed}` : `f = ${formatValue(reference.f)} (original design, outside the budget)`,
      ]);
      rows.push(['Per minute', stats.perMinute === null ? '—' : stats.perMinute.toFixed(1)]);
      if (stats.best) {
        const labels = record.design.variables;
        const x = stats.best.x.map((v, i) => `${labels[i]?.label ?? `x${i + 1}`} = ${formatValue(v)}${labels[i]?.unit ? ' ' + labels[i]!.unit : ''}`);
        rows.push(['Best f', `${formatValue(stats.best.f)} (#${stats.best.id}) at ${x.join(', ')}`]);
      } else {
        rows.push(['Best f', '—']);
      }
      rows.push(['Active points', String(stats.activePoints)]);
      rows.push(['In flight', String(stats.inFlight)]);
      rows.push(['Elapsed', formatDuration(stats.elapsedMs)]);
      if (record.status !== 'finished') rows.push(['Time left', stats.remainingMs === null ? '—' : `about ${formatDuration(stats.remainingMs)}`]);
      if (stats.finishMessage) rows.push(['GLODS', stats.finishMessage]);
    }
    const nodes = rows.flatMap(([term, value]) => {
      const dt = document.createElement('dt');
      dt.textContent = term;
      const dd = document.createElement('dd');
      dd.textContent = value;
      dd.dataset.fact = term;
      return [dt, dd];
    });
    this.ui.facts.replaceChildren(...nodes);
  }

  private renderSlots(): void {
    const states = this.pool.states();
    const items = states.map((slot) => {
      const item = document.createElement('li');
      item.className = slot.label ? 'slot busy' : 'slot';
      const name = document.createElement('span');
      name.className = 'slot-name';
      name.textContent = `Worker ${slot.index + 1}`;
      const bar = document.createElement('progress');
      bar.max = 1;
      bar.value = slot.label ? slot.progress : 0;
      bar.setAttribute('aria-label', `worker ${slot.index + 1}: share of the track simulated`);
      const share = document.createElement('span');
      share.className = 'slot-share';
      share.textContent = slot.label ? `${Math.round(slot.progress * 100)} %` : '';
      const label = document.createElement('span');
      label.className = 'slot-label';
      label.textContent = (slot.label ?? 'idle') + (slot.retiring ? ' (leaves the pool after this task)' : '');
      item.append(name, bar, share, label);
      return item;
    });
    this.ui.slots.replaceChildren(...items);
  }
}
