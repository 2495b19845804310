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

/** One contact candidate of a wheel (crate contact::ContactPoint; points in the track frame, m). */
export interface ContactCandidate {
  candidate: 'tread' | 'flange';
  /** A local minimum of the wheel–rail gap exists in this region of the wheel profile. */
  found: boolean;
  /** Indentation > 0 at the rigid rest position. */
  in_contact: boolean;
  wheel_point: [number, number, number];
  rail_point: [number, number, number];
  normal: [number, number, number];
  /** Gap along the canted rail's z axis (m). */
  gap: number;
  indentation: number;
  /** Angle of the normal from the track's z axis (rad), + towards the track centre. */
  contact_angle: number;
  /** Wheel radius at the contact point (m). */
  rolling_radius: number;
}

/** `contact_geometry` (crate/src/wasm/contact.rs): the wheelset at rest at a lateral shift. */
export interface ContactGeometry {
  lateral_shift: number;
  rest: {
    lateral_shift: number;
    vertical: number;
    roll: number;
    left: { rolling_radius: number; contact_angle: number; candidate: 'tread' | 'flange' };
    right: { rolling_radius: number; contact_angle: number; candidate: 'tread' | 'flange' };
    radius_difference: number;
  };
  /** Profiles as [y, z] points (m, track frame, y + left, z + up). */
  left_wheel: [number, number][];
  right_wheel: [number, number][];
  left_rail: [number, number][];
  right_rail: [number, number][];
  left_tread: ContactCandidate;
  left_flange: ContactCandidate;
  right_tread: ContactCandidate;
  right_flange: ContactCandidate;
}

/** `rolling_radius_difference`: Δr(y) for y = −10 … +10 mm and the EN 15302 equivalent conicity. */
export interface RollingRadiusCurve {
  amplitude_m: number;
  equivalent_conicity: number;
  lateral_shift_m: number[];
  radius_difference_m: number[];
  left_contact_angle_rad: number[];
  right_contact_angle_rad: number[];
  left_candidate: ('tread' | 'flange')[];
  right_candidate: ('tread' | 'flange')[];
}

export interface Methods {
  init: { params: { module: WebAssembly.Module }; result: { version: string } };
  version: { params: Record<string, never>; result: string };
  default_study: { params: Record<string, never>; result: string };
  scenario_study: { params: { name: string }; result: string };
  validate_study: { params: { study: string }; result: FieldError[] };
  track_summary: { params: { study: string }; result: TrackSummary };
  track_samples: { params: { study: string; step_m: number }; result: TrackSamples };
  contact_geometry: { params: { study: string; lateral_shift_m: number }; result: ContactGeometry };
  rolling_radius_difference: { params: { study: string; amplitude_m: number }; result: RollingRadiusCurve };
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
  'contact_geometry',
  'rolling_radius_difference',
];

export function isMethod(value: unknown): value is Method {
  return typeof value === 'string' && (METHODS as readonly string[]).includes(value);
}
