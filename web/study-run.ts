// A whole optimisation study run by the page (paper §5): the reference run of the
// original design first, then GLODS (paper §5.2) driven through the wasm ask/tell object in the
// page's main thread, every design point evaluated in the worker pool (web/pool.ts, one point per
// worker in flight), every evaluation stored in IndexedDB (web/store.ts) the moment it arrives.
//
// Flow of `start()`:
//   1. `study_design` of the study (main-thread wasm): variables, x⁰, GLODS configuration, fixed
//      weights or null.
//   2. The GLODS optimiser is created from the study's configuration with the run's budget and
//      poll batch, and the StudyRecord is stored (status running) before any evaluation.
//   3. The reference run: the study as it stands (x = null); it derives eq. (11)'s weights when
//      the study has none (`derive_weights`), else it uses the study's fixed weights. It is stored
//      with role 'reference' and id null: outside the budget. Every later evaluation uses its
//      weights. A reference run that fails when the weights must come from it stops the study
//      (paused, with the message): nothing can be scored without weights.
//   4. GLODS: `ask()` a batch, feed its points to the pool (never more in flight than workers),
//      `tell([{id, f}])` each value as it arrives, in any order; when the batch is complete, ask
//      again; until `is_finished()`. GLODS merges a batch in generation order once it is
//      complete, so the worker count never changes the run: the same study, budget and poll
//      batch give the same evaluations (ids, points, values) with 1 or 7 workers.
//   - A derailed run is f = +∞ (eq. 18): told and recorded as such. An evaluation that could not
//     be made (the worker crashed, the solver threw) is told as f: null (NaN: logged, never
//     merged) and recorded with `failedRecord`; the study goes on.
//   - After every told value the record (the new evaluation and `state_json()` after the tell) is
//     written in one transaction, so what GLODS was told and what is stored always agree; and the
//     next value is told only once that transaction has completed (results that arrive meanwhile
//     wait their turn), so a reload at any moment loses no told evaluation: what was told is
//     stored, what was not is asked again by the resumed GLODS and evaluated then.
//
// Pause: no new point is fed; the points in flight finish and are stored; then status paused.
// Cancel: `pool.cancelGroup(group)` terminates the workers busy with this run's points (they are
// replaced) and drops its queued points; their points are not told; status cancelled. The pool
// is the page's one pool (web/pool.ts): the preliminary studies and the time histories share it
// under their own groups, and the run's cancel leaves their tasks running. Resume (after pause, cancel, a reload or a closed tab): GLODS is
// restored from the stored state and `ask()` returns exactly the points of the pending batch
// that were not told yet, which are evaluated again; nothing told is evaluated twice.
//
// Decisions where the issue is silent (documented for the report):
// - Poll batch: the study's GLODS configuration polls opportunistically one point at a time
//   (railopt's default for one evaluator), which would keep one worker busy. The run polls
//   complete poll sets instead, adding further active centres until a batch holds at least
//   `pollBatch` points (GLODS `min_poll_batch`; default 2n, one whole poll set). It is part of the
//   algorithm, not of the machine: the same on every worker count, and the same configuration as
//   `railopt optimize STUDY --poll-chunk 0 --min-poll-batch N` natively. `pollBatch` 0 keeps the
//   study's own polling.
// - The reference run goes alone, before GLODS, even with fixed weights, so it is always the
//   first record; it costs one run's time.
// - Elapsed time counts only the time the run was running (across sessions), so evaluations per
//   minute and the time left mean the machine's rate, not the time the tab was closed.
// - One tab runs a study at a time: two tabs that open the same running study would both resume
//   it and overwrite each other's record (each write stays consistent in itself: evaluations and
//   GLODS state of one tab). Not guarded (no cross-tab lock yet).

import initWasm, { GlodsOptimizer, study_design } from '../worker/pkg/railopt.js';
import type { EvaluateResult, Method, Params, Result, StudyDesign } from '../worker/protocol';
import { CancelledError, type SlotState, type TaskOptions } from './pool';
import { failedRecord, recordOf, type EvaluationRecord, type StudyRecord, type StudyStatus } from './records';
import { studyKey, type StudyStore } from './store';
import { runConfig } from './glods-config';

/** One point GLODS asked for. */
export interface AskedPoint {
  id: number;
  x: number[];
}

/** The GLODS ask/tell object (crate/src/wasm/glods.rs `GlodsOptimizer`). */
export interface GlodsLike {
  ask(): { batch: number; points: AskedPoint[] };
  tell(results: { id: number; f: number | null }[]): void;
  state_json(): string;
  best(): { id: number; x: number[]; f: number } | null;
  active_points(): unknown[];
  is_finished(): boolean;
  finish_message(): string | undefined;
  evaluations_used(): number;
  fingerprint(): string;
  /** Raises (or lowers, not below the evaluations asked) the budget; a run ended on its budget goes on. */
  set_budget(budget: number): void;
  free(): void;
}

/** The main-thread wasm the run needs: GLODS and the study's design. */
export interface GlodsApi {
  create(configJson: string): GlodsLike;
  restore(stateJson: string): GlodsLike;
  studyDesign(study: string): StudyDesign;
}

/** The part of WorkerPool the run uses. */
export interface PoolLike {
  readonly size: number;
  readonly busy: number;
  /** Tasks of `group` in flight. */
  busyIn(group: string): number;
  run<M extends Method>(method: M, params: Params<M>, options: TaskOptions): Promise<Result<M>>;
  /** Cancels only the tasks of `group` (the run's own points). */
  cancelGroup(group: string): void;
  states(): SlotState[];
  onChange(listener: () => void): () => void;
}

/** Instantiates the wasm in this thread from the page's compiled module (worker/pkg, --target web). */
export async function loadGlodsApi(module: WebAssembly.Module): Promise<GlodsApi> {
  await initWasm({ module_or_path: module });
  return {
    create: (config) => new GlodsOptimizer(config) as unknown as GlodsLike,
    restore: (state) => GlodsOptimizer.fromStateJson(state) as unknown as GlodsLike,
    studyDesign: (study) => study_design(study) as StudyDesign,
  };
}

/** Settings of a run, chosen in the run card before it starts. */
export interface RunSettings {
  /** GLODS evaluations (the reference run is outside). */
  budget: number;
  /** Workers of the pool (does not change the run). */
  workers: number;
  /** GLODS `min_poll_batch` with complete polling; 0: the study's own polling. */
  pollBatch: number;
}

/** Where the run is. */
export type RunPhase = 'idle' | 'running' | 'pausing' | 'paused' | 'cancelled' | 'finished';

/** Live figures of the run, for the progress view. */
export interface RunStats {
  phase: RunPhase;
  /** GLODS evaluations recorded (failed ones included). */
  done: number;
  budget: number;
  failed: number;
  derailed: number;
  /** Points being evaluated now. */
  inFlight: number;
  /** GLODS evaluations per minute of running time (null before the first). */
  perMinute: number | null;
  /** Running time so far, ms (all sessions). */
  elapsedMs: number;
  /** Estimated running time left, ms (null before the first GLODS evaluation). */
  remainingMs: number | null;
  /** Best finite f of GLODS so far. */
  best: { id: number; x: number[]; f: number } | null;
  /** GLODS active points (approximations of local minimisers). */
  activePoints: number;
  /** Evaluations this controller sent to the pool (re-evaluations after a resume included). */
  launched: number;
  /** GLODS evaluations the record held when this controller opened it from the store. */
  opened: number;
  finishMessage: string | null;
  /** Why the run stopped short (the reference run failed, a write failed), or null. */
  problem: string | null;
}

const recordListeners = new Set<(record: StudyRecord) => void>();
const clearedListeners = new Set<() => void>();
let latestRecord: StudyRecord | null = null;

/**
 * Calls `listener` with the run's StudyRecord whenever it changes (an evaluation arrived, the
 * status changed, a stored run was opened). The record is the run's own object: read it, do not
 * change it. Returns the function that removes the listener.
 */
export function onRecordChange(listener: (record: StudyRecord) => void): () => void {
  recordListeners.add(listener);
  return () => recordListeners.delete(listener);
}

/**
 * Calls `listener` when the study on screen has no run (a study without a stored record was
 * opened): the views drop what they drew from the previous record. Returns the remover.
 */
export function onRecordCleared(listener: () => void): () => void {
  clearedListeners.add(listener);
  return () => clearedListeners.delete(listener);
}

/** The record last published (the study on screen's run), or null when it has none. */
export function currentRecord(): StudyRecord | null {
  return latestRecord;
}

function clearRecord(): void {
  if (latestRecord === null) return;
  latestRecord = null;
  for (const listener of clearedListeners) {
    try {
      listener();
    } catch (error) {
      console.error(error);
    }
  }
}

function publish(record: StudyRecord): void {
  latestRecord = record;
  for (const listener of recordListeners) {
    try {
      listener(record);
    } catch (error) {
      console.error(error);
    }
  }
}

function messageOf(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

function studyName(text: string): string {
  try {
    const name = (JSON.parse(text) as { name?: unknown }).name;
    return typeof name === 'string' && name ? name : 'study';
  } catch {
    return 'study';
  }
}

/** A short label of a design point for the worker view: `#12 x = [1.00e+6, …, 0.500]`. */
export function pointLabel(id: number | null, x: number[] | null): string {
  const head = id === null ? 'reference' : `#${id}`;
  if (!x) return `${head} (original design)`;
  return `${head} x = [${x.map((v) => (Math.abs(v) >= 1e4 ? v.toExponential(2) : v.toPrecision(3))).join(', ')}]`;
}

/** The ids GLODS has been told, from its state JSON (evaluations whose f is not null). */
export function toldIds(stateJson: string): number[] {
  const state = JSON.parse(stateJson) as { evaluations: { id: number; f: unknown }[] };
  return state.evaluations.filter((e) => e.f !== null && e.f !== undefined).map((e) => e.id);
}

export { runConfig };

export interface StudyRunDeps {
  glods: GlodsApi;
  store: StudyStore;
  /** The pool to evaluate on, of `workers` workers (the page's one pool, resized). */
  pool(workers: number): PoolLike;
  /** The pool group of this run's tasks (RUN_GROUP when absent): cancel cancels only these. */
  group?: string;
  /** Clock in ms (Date.now). */
  now?: () => number;
}

/** The pool group of a study run's evaluations. */
export const RUN_GROUP = 'study run';

/** One study's run: start, pause, resume, cancel; the record and the live figures. */
export class StudyRun {
  private record: StudyRecord | null = null;
  private optimizer: GlodsLike | null = null;
  private poolInUse: PoolLike | null = null;
  private phaseNow: RunPhase = 'idle';
  /** Asked points of the current batch not sent to the pool yet. */
  private queue: AskedPoint[] = [];
  private readonly inFlight = new Map<number | 'reference', AskedPoint | null>();
  /** Incremented by cancel: results of an older epoch are dropped (their points stay untold). */
  private epoch = 0;
  private sessionStart: number | null = null;
  private launchedCount = 0;
  private openedCount = 0;
  private problemText: string | null = null;
  private readonly listeners = new Set<() => void>();
  private waiters: (() => void)[] = [];
  /** The arrivals being told and stored, one after the other (each waits for the last write). */
  private journal: Promise<void> = Promise.resolve();
  private readonly now: () => number;
  /** The pool group of this run's evaluations. */
  readonly group: string;

  constructor(private readonly deps: StudyRunDeps) {
    this.now = deps.now ?? Date.now;
    this.group = deps.group ?? RUN_GROUP;
  }

  get phase(): RunPhase {
    return this.phaseNow;
  }

  /** The run's record (the live object), or null before a study with a run is opened. */
  get current(): StudyRecord | null {
    return this.record;
  }

  /** Whether points are being evaluated (running or pausing). */
  get active(): boolean {
    return this.phaseNow === 'running' || this.phaseNow === 'pausing';
  }

  /** Calls `listener` after every change of the run (evaluation, phase). */
  onChange(listener: () => void): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /**
   * Opens the stored run of `study`, if there is one (shown and published, not resumed: a stored
   * status 'running' means the page was closed mid-run; call `resume()`). Not while active.
   */
  async open(study: string): Promise<StudyRecord | null> {
    if (this.active) throw new Error('a study is running: pause or cancel it first');
    this.dropOptimizer();
    this.record = null;
    this.problemText = null;
    this.queue = [];
    const stored = await this.deps.store.get(studyKey(study));
    this.record = stored;
    this.launchedCount = 0;
    this.openedCount = stored?.evaluations.filter((e) => e.role === 'glods').length ?? 0;
    this.phaseNow = !stored ? 'idle' : stored.status === 'running' ? 'paused' : stored.status;
    if (stored) publish(stored);
    else clearRecord();
    this.changed();
    return stored;
  }

  /**
   * Takes over the run of a shared link whose GLODS state was rebuilt (web/share-replay.ts): when
   * this browser holds no run of the study yet, the record is stored as the study's run (a
   * 'running' one as paused) and opened, so Resume goes on with it. A stored run of the same
   * study is kept and nothing is adopted. Returns whether the record was adopted.
   */
  async adopt(shared: StudyRecord): Promise<boolean> {
    if (this.active || !shared.glods_state) return false;
    const key = studyKey(shared.study);
    if (await this.deps.store.get(key)) return false;
    const record: StudyRecord = { ...shared, key, status: shared.status === 'running' ? 'paused' : shared.status, updated: this.now() };
    await this.deps.store.put(record);
    await this.open(shared.study);
    return true;
  }

  /** Starts a new run of `study` (replacing a stored run of the same study). */
  async start(study: string, settings: RunSettings): Promise<void> {
    if (this.active) throw new Error('a study is running: pause or cancel it first');
    const budget = Math.floor(settings.budget);
    if (!(budget >= 1)) throw new Error(`budget: ${settings.budget} must be a whole number ≥ 1`);
    const design = this.deps.glods.studyDesign(study);
    this.dropOptimizer();
    const config = runConfig(design, { budget, pollBatch: settings.pollBatch });
    const optimizer = this.deps.glods.create(config);
    const now = this.now();
    this.optimizer = optimizer;
    this.queue = [];
    this.problemText = null;
    this.launchedCount = 0;
    this.openedCount = 0;
    this.record = {
      key: studyKey(study),
      name: studyName(study),
      study,
      design,
      weights: design.weights ? JSON.stringify(design.weights) : null,
      glods_state: optimizer.state_json(),
      evaluations: [],
      status: 'running',
      finish_message: null,
      workers: settings.workers,
      created: now,
      updated: now,
      budget,
      poll_batch: settings.pollBatch,
      elapsed_ms: 0,
      glods_config: config,
    };
    this.run(settings.workers);
  }

  /** Goes on with the opened run (paused, cancelled, or interrupted by a reload). */
  resume(workers?: number, budget?: number): void {
    const record = this.record;
    if (!record) throw new Error('no run to resume: start one');
    if (this.phaseNow === 'pausing') {
      // Pause asked but the points in flight are not back yet: simply keep going.
      this.phaseNow = 'running';
      this.pump();
      this.changed();
      return;
    }
    if (this.active) return;
    const current = record.budget ?? record.design.glods_config.budget;
    const raise = budget !== undefined && Math.floor(budget) !== current;
    if (record.status === 'finished' && !(raise && Math.floor(budget!) > current)) {
      throw new Error('the run is finished: raise the budget to go on, or start a new one');
    }
    if (!this.optimizer) {
      if (!record.glods_state) throw new Error('the stored run has no GLODS state: start a new one');
      this.optimizer = this.deps.glods.restore(record.glods_state);
    }
    if (raise) {
      this.optimizer.set_budget(Math.floor(budget!));
      record.budget = Math.floor(budget!);
      const told = record.evaluations.filter((e) => e.role === 'glods').length;
      record.budget_changes = [...(record.budget_changes ?? []), [told, record.budget]];
      record.glods_state = this.optimizer.state_json();
      if (record.status === 'finished') {
        if (this.optimizer.is_finished()) throw new Error(`GLODS does not go on: ${this.optimizer.finish_message() ?? 'it has ended'}`);
        record.status = 'paused';
        record.finish_message = null;
      }
    }
    this.problemText = null;
    this.run(workers ?? record.workers);
  }

  /** Stops feeding new points; the ones in flight finish and are stored, then the run is paused. */
  pause(): void {
    if (this.phaseNow !== 'running') return;
    this.phaseNow = 'pausing';
    this.changed();
    this.pump();
  }

  /** Terminates the workers busy with this run's points (replaced by fresh ones); their points are not told. */
  cancel(): void {
    if (!this.active || !this.poolInUse) return;
    this.epoch += 1;
    this.queue = [];
    this.inFlight.clear();
    this.poolInUse.cancelGroup(this.group);
    this.settle('cancelled');
  }

  /** Resolves when the run is no longer active (paused, cancelled, finished). */
  settled(): Promise<void> {
    if (!this.active) return Promise.resolve();
    return new Promise((resolve) => this.waiters.push(resolve));
  }

  /** The pool the run uses (for the worker view). */
  get pool(): PoolLike | null {
    return this.poolInUse;
  }

  stats(): RunStats {
    const record = this.record;
    const glods = record?.evaluations.filter((e) => e.role === 'glods') ?? [];
    const elapsedMs = (record?.elapsed_ms ?? 0) + (this.sessionStart === null ? 0 : this.now() - this.sessionStart);
    const done = glods.length;
    const budget = record?.budget ?? record?.design.glods_config.budget ?? 0;
    let best: RunStats['best'] = null;
    for (const e of glods) {
      if (e.id !== null && Number.isFinite(e.f) && (!best || e.f < best.f)) best = { id: e.id, x: e.x, f: e.f };
    }
    const perMinute = done > 0 && elapsedMs > 0 ? (done * 60_000) / elapsedMs : null;
    const finished = record?.status === 'finished';
    const remainingMs = finished ? 0 : done > 0 ? (Math.max(0, budget - done) * elapsedMs) / done : null;
    let activePoints = 0;
    try {
      activePoints = this.optimizer?.active_points().length ?? 0;
    } catch {
      activePoints = 0;
    }
    return {
      phase: this.phaseNow,
      done,
      budget,
      failed: glods.filter((e) => e.failed !== null).length,
      derailed: glods.filter((e) => e.derailed).length,
      inFlight: this.inFlight.size,
      perMinute,
      elapsedMs,
      remainingMs,
      best,
      activePoints,
      launched: this.launchedCount,
      opened: this.openedCount,
      finishMessage: record?.finish_message ?? null,
      problem: this.problemText,
    };
  }

  // ---------------------------------------------------------------------------------------------

  private run(workers: number): void {
    const record = this.record!;
    this.poolInUse = this.deps.pool(workers);
    record.workers = this.poolInUse.size;
    record.status = 'running';
    this.phaseNow = 'running';
    this.sessionStart = this.now();
    this.write();
    publish(record);
    this.changed();
    this.pump();
  }

  /** Whether the reference run is still to be made before GLODS. */
  private referenceDue(): boolean {
    const record = this.record!;
    if (record.weights === null) return true;
    return !record.evaluations.some((e) => e.role === 'reference');
  }

  private pump(): void {
    if (this.phaseNow === 'running') {
      try {
        this.fill();
      } catch (error) {
        // A GLODS call failed (a bug or a damaged stored state): stop, say why.
        this.problemText = `GLODS failed: ${messageOf(error)}`;
        console.error(error);
        this.phaseNow = 'pausing';
      }
    }
    if (this.phaseNow === 'pausing' && this.inFlight.size === 0) this.settle('paused');
  }

  private fill(): void {
    const pool = this.poolInUse!;
    if (this.referenceDue()) {
      if (this.inFlight.size === 0) this.launchReference();
      return;
    }
    const optimizer = this.optimizer!;
    while (this.phaseNow === 'running' && this.inFlight.size < pool.size) {
      if (this.queue.length === 0) {
        // The batch is complete only when nothing is in flight: GLODS asks the next one then.
        if (this.inFlight.size > 0) return;
        const batch = optimizer.is_finished() ? { points: [] } : optimizer.ask();
        if (batch.points.length === 0) {
          this.finish();
          return;
        }
        this.queue = batch.points.filter((p) => !this.inFlight.has(p.id));
        if (this.queue.length === 0) return;
      }
      this.launch(this.queue.shift()!);
    }
  }

  private launchReference(): void {
    const record = this.record!;
    const derive = record.design.weights === null;
    const epoch = this.epoch;
    this.inFlight.set('reference', null);
    this.launchedCount += 1;
    this.changed();
    this.poolInUse!
      .run(
        'evaluate',
        { study: record.study, x: null, weights: derive ? null : record.weights, derive_weights: derive },
        { label: pointLabel(null, null), group: this.group },
      )
      .then(
        (result) => this.inTurn(() => this.referenceArrived(epoch, result, null)),
        (error: unknown) => this.inTurn(() => this.referenceArrived(epoch, null, error)),
      );
  }

  /** Runs `step` once every earlier arrival has been told and stored. */
  private inTurn(step: () => Promise<void>): void {
    this.journal = this.journal.then(step).catch((error: unknown) => console.error(error));
  }

  private async referenceArrived(epoch: number, result: EvaluateResult | null, error: unknown): Promise<void> {
    if (epoch !== this.epoch || error instanceof CancelledError || !this.inFlight.has('reference')) return;
    const record = this.record!;
    this.inFlight.delete('reference');
    const derive = record.design.weights === null;
    // A retried reference replaces the failed one.
    record.evaluations = record.evaluations.filter((e) => e.role !== 'reference');
    if (result) {
      record.evaluations.unshift(recordOf(result.evaluation, null, 'reference', result.wall_ms));
      if (derive) record.weights = result.weights;
    } else {
      const message = messageOf(error);
      record.evaluations.unshift(failedRecord(record.design.original_x, null, 'reference', message));
      if (derive) {
        this.problemText = `The reference run failed, and the weights of eq. (11) come from it, so the study cannot go on: ${message}`;
        if (this.phaseNow === 'running') this.phaseNow = 'pausing';
      }
    }
    await this.write();
    // A new run started while this was being stored (after a pause or cancel): nothing more here.
    if (this.record !== record) return;
    publish(record);
    this.changed();
    this.pump();
  }

  private launch(point: AskedPoint): void {
    const record = this.record!;
    const epoch = this.epoch;
    this.inFlight.set(point.id, point);
    this.launchedCount += 1;
    this.poolInUse!
      .run(
        'evaluate',
        { study: record.study, x: point.x, weights: record.weights, derive_weights: false },
        { label: pointLabel(point.id, point.x), group: this.group },
      )
      .then(
        (result) => this.inTurn(() => this.arrived(epoch, point, result, null)),
        (error: unknown) => this.inTurn(() => this.arrived(epoch, point, null, error)),
      );
  }

  private async arrived(epoch: number, point: AskedPoint, result: EvaluateResult | null, error: unknown): Promise<void> {
    if (epoch !== this.epoch || error instanceof CancelledError || !this.inFlight.has(point.id)) return;
    this.inFlight.delete(point.id);
    const record = this.record!;
    let entry: EvaluationRecord;
    if (result) {
      entry = recordOf(result.evaluation, point.id, 'glods', result.wall_ms);
      // The point GLODS asked for, bit for bit (the solver echoes it).
      entry.x = point.x.slice();
    } else {
      entry = failedRecord(point.x, point.id, 'glods', messageOf(error));
    }
    try {
      // +∞ for a derailment (eq. 18); null (NaN: logged, never merged) for a failed evaluation.
      this.optimizer!.tell([{ id: point.id, f: entry.failed !== null || Number.isNaN(entry.f) ? null : entry.f }]);
    } catch (tellError) {
      this.problemText = `GLODS refused evaluation #${point.id}: ${messageOf(tellError)}`;
      console.error(tellError);
      this.phaseNow = this.phaseNow === 'running' ? 'pausing' : this.phaseNow;
      this.pump();
      this.changed();
      return;
    }
    record.evaluations.push(entry);
    record.glods_state = this.optimizer!.state_json();
    // Durable before the next value is told (the journal waits for this).
    await this.write();
    if (this.record !== record) return;
    publish(record);
    this.changed();
    this.pump();
  }

  private finish(): void {
    const record = this.record!;
    record.finish_message = this.optimizer?.finish_message() ?? 'GLODS asked for no further point';
    this.settle('finished');
  }

  private settle(phase: 'paused' | 'cancelled' | 'finished'): void {
    const record = this.record;
    if (record && this.sessionStart !== null) record.elapsed_ms = (record.elapsed_ms ?? 0) + (this.now() - this.sessionStart);
    this.sessionStart = null;
    this.phaseNow = phase;
    if (record) {
      record.status = phase satisfies StudyStatus;
      if (phase !== 'finished') record.finish_message = null;
      this.write();
      publish(record);
    }
    this.changed();
    for (const resolve of this.waiters.splice(0)) resolve();
  }

  /**
   * Stores the record as it is now (one transaction: the evaluations and the GLODS state
   * together; the record is copied during the call). Resolves when the transaction has
   * completed, or failed (then the problem is shown and the run goes on).
   */
  private write(): Promise<void> {
    const record = this.record;
    if (!record) return Promise.resolve();
    record.updated = this.now();
    // Keep the stored elapsed time current, without counting the session twice.
    const stored =
      this.sessionStart !== null && this.active ? { ...record, elapsed_ms: (record.elapsed_ms ?? 0) + (this.now() - this.sessionStart) } : record;
    return this.deps.store.put(stored).catch((error: unknown) => this.writeFailed(error));
  }

  private writeFailed(error: unknown): void {
    this.problemText = `The run could not be stored (${messageOf(error)}); it goes on, but a reload would lose it.`;
    console.warn(error);
    this.changed();
  }

  private dropOptimizer(): void {
    try {
      this.optimizer?.free();
    } catch {
      // Already freed.
    }
    this.optimizer = null;
  }

  private changed(): void {
    for (const listener of this.listeners) listener();
  }
}
