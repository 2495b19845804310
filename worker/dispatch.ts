// The worker's request handler, independent of how the wasm is loaded, so it can be tested with
// a stand-in solver. Every request gets exactly one reply with its id; nothing a request contains
// can make the handler throw: failures become `{ ok: false, error }` replies.

import {
  isMethod,
  type ContactGeometry,
  type FieldError,
  type Method,
  type Response,
  type RollingRadiusCurve,
  type TrackSamples,
  type TrackSummary,
} from './protocol';

/** The wasm functions the worker calls (CONTRACTS.md, crate/src/wasm/*.rs). */
export interface SolverApi {
  solver_version(): string;
  default_study(): string;
  scenario_study(name: string): string;
  validate_study(json: string): FieldError[];
  track_summary(json: string): TrackSummary;
  track_samples(json: string, step_m: number): TrackSamples;
  contact_geometry(json: string, lateral_shift_m: number): ContactGeometry;
  rolling_radius_difference(json: string, amplitude_m: number): RollingRadiusCurve;
}

/** Instantiates the wasm from a compiled module and returns its functions. */
export type SolverLoader = (module: WebAssembly.Module) => Promise<SolverApi>;

function messageOf(error: unknown): string {
  if (error instanceof WebAssembly.RuntimeError) {
    return `the solver crashed (${error.message}); this is a bug in railopt, please report the study`;
  }
  if (error instanceof Error) return error.message;
  return String(error);
}

function record(value: unknown): Record<string, unknown> | null {
  return typeof value === 'object' && value !== null && !Array.isArray(value)
    ? (value as Record<string, unknown>)
    : null;
}

function text(params: Record<string, unknown>, key: string): string {
  const value = params[key];
  if (typeof value !== 'string') throw new Error(`params.${key}: must be a string`);
  return value;
}

function positive(params: Record<string, unknown>, key: string): number {
  const value = params[key];
  if (typeof value !== 'number' || !Number.isFinite(value) || value <= 0) {
    throw new Error(`params.${key}: must be a number > 0`);
  }
  return value;
}

function finite(params: Record<string, unknown>, key: string): number {
  const value = params[key];
  if (typeof value !== 'number' || !Number.isFinite(value)) throw new Error(`params.${key}: must be a finite number`);
  return value;
}

export class Dispatcher {
  private solver: SolverApi | null = null;
  private loading: Promise<SolverApi> | null = null;

  constructor(private readonly load: SolverLoader) {}

  async handle(message: unknown): Promise<Response> {
    const request = record(message);
    const id = typeof request?.id === 'number' ? request.id : -1;
    const method = request?.method;
    if (!request || !isMethod(method)) {
      return { id, ok: false, error: { method: String(method), message: `unknown request ${JSON.stringify(method)}` } };
    }
    try {
      const params = record(request.params) ?? {};
      return { id, ok: true, result: await this.call(method, params) };
    } catch (error) {
      return { id, ok: false, error: { method, message: messageOf(error) } };
    }
  }

  private async call(method: Method, params: Record<string, unknown>): Promise<unknown> {
    if (method === 'init') {
      const module = params.module;
      if (!(module instanceof WebAssembly.Module)) throw new Error('params.module: must be a WebAssembly.Module');
      this.loading ??= this.load(module);
      this.solver = await this.loading;
      return { version: this.solver.solver_version() };
    }
    const solver = this.solver;
    if (!solver) throw new Error(`the solver is not loaded yet (send "init" before "${method}")`);
    switch (method) {
      case 'version':
        return solver.solver_version();
      case 'default_study':
        return solver.default_study();
      case 'scenario_study':
        return solver.scenario_study(text(params, 'name'));
      case 'validate_study':
        return solver.validate_study(text(params, 'study'));
      case 'track_summary':
        return solver.track_summary(text(params, 'study'));
      case 'track_samples':
        return solver.track_samples(text(params, 'study'), positive(params, 'step_m'));
      case 'contact_geometry':
        return solver.contact_geometry(text(params, 'study'), finite(params, 'lateral_shift_m'));
      case 'rolling_radius_difference':
        return solver.rolling_radius_difference(text(params, 'study'), positive(params, 'amplitude_m'));
    }
  }
}
