// The typed request/response protocol between the page and the solver worker.
//
// page → worker   { id, method, params }            (Request)
// worker → page   { id, ok: true, result }          (Response, success)
//                 { id, ok: false, error: { method, message } }
//
// The first request is always `init`, which hands the worker the compiled WebAssembly.Module
// (compiled once by the page and shared by every worker it starts). Requests are answered
// one at a time in order; each carries an id so the page can have several in flight.
// Later issues add methods (simulate, evaluate …) by extending `Methods`.

/** One validation error of a study: the field path (`vehicle.bodies[2].mass`) and what is wrong. */
export interface FieldError {
  path: string;
  message: string;
}

export type ZoneName = 'tangent' | 'transition' | 'curve';

/** `track_summary` (CONTRACTS.md): length, speed for the study's NCA, zones, D1-band std. */
export interface TrackSummary {
  length_m: number;
  speed_mps: number;
  nca_mps2: number;
  zones: { zone: ZoneName; start_m: number; end_m: number }[];
  irregularity_std_d1_mm: {
    left_lateral: number;
    left_vertical: number;
    right_lateral: number;
    right_vertical: number;
  };
}

/** `track_samples` (CONTRACTS.md): equal-length arrays, one entry per sampled distance. */
export interface TrackSamples {
  s_m: number[];
  x_m: number[];
  y_m: number[];
  heading_rad: number[];
  curvature_per_m: number[];
  cant_rad: number[];
  zone: ZoneName[];
  left_lateral_mm: number[];
  left_vertical_mm: number[];
  right_lateral_mm: number[];
  right_vertical_mm: number[];
}

export interface Methods {
  init: { params: { module: WebAssembly.Module }; result: { version: string } };
  version: { params: Record<string, never>; result: string };
  default_study: { params: Record<string, never>; result: string };
  scenario_study: { params: { name: string }; result: string };
  validate_study: { params: { study: string }; result: FieldError[] };
  track_summary: { params: { study: string }; result: TrackSummary };
  track_samples: { params: { study: string; step_m: number }; result: TrackSamples };
}

export type Method = keyof Methods;
export type Params<M extends Method> = Methods[M]['params'];
export type Result<M extends Method> = Methods[M]['result'];

export interface Request<M extends Method = Method> {
  id: number;
  method: M;
  params: Params<M>;
}

export interface ErrorReply {
  method: string;
  message: string;
}

export type Response =
  | { id: number; ok: true; result: unknown }
  | { id: number; ok: false; error: ErrorReply };

export const METHODS: readonly Method[] = [
  'init',
  'version',
  'default_study',
  'scenario_study',
  'validate_study',
  'track_summary',
  'track_samples',
];

export function isMethod(value: unknown): value is Method {
  return typeof value === 'string' && (METHODS as readonly string[]).includes(value);
}
