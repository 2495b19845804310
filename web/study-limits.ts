// What the page can show of a study, checked before it is shown: the page draws a row per body,
// spring-damper, section, quantity and design variable (summary and editor) and a shaded band
// per track zone, all in the main thread, so a study far larger than any real vehicle (a link
// with 20 000 bodies kept the page busy for minutes) is refused with the field and the limit.
// A `kind: measured` irregularity names a file that only the CLI can read: refused here with a
// message that says so, rather than failing later when the track is built. The limits are some
// ten times the paper's study (7 bodies, 36 spring-dampers, 16 quantities, 13 design variables).
// Runs in the worker (worker/dispatch.ts `check_study`, worker/open-link.ts), on parsed JSON.

import type { FieldError } from '../worker/protocol';

/** Longest list of each kind the page shows (path in the study → most elements). */
export const PAGE_LIMITS: readonly { path: string; max: number; what: string }[] = [
  { path: 'vehicle.bodies', max: 64, what: 'bodies' },
  { path: 'vehicle.spring_dampers', max: 512, what: 'spring-dampers' },
  { path: 'vehicle.measurement_points', max: 256, what: 'measurement points' },
  { path: 'track.sections', max: 1000, what: 'sections' },
  { path: 'homologation.quantities', max: 128, what: 'quantities' },
  { path: 'design_variables', max: 128, what: 'design variables' },
];

/** Most track zones (sections × repeats) the page draws. */
export const MAX_TRACK_ZONES = 20_000;

/** The message for a study whose irregularities are a measured file. */
export const MEASURED_MESSAGE =
  'this study needs a measured irregularity file, which only the CLI can read (embed the record as {"kind": "samples", …} to open it here)';

function child(value: unknown, key: string): unknown {
  return typeof value === 'object' && value !== null && !Array.isArray(value) ? (value as Record<string, unknown>)[key] : undefined;
}

function at(study: unknown, path: string): unknown {
  return path.split('.').reduce<unknown>((value, key) => child(value, key), study);
}

/** The page's own errors for a parsed study (empty when the page can show it). */
export function pageLimitErrors(study: unknown): FieldError[] {
  const errors: FieldError[] = [];
  for (const { path, max, what } of PAGE_LIMITS) {
    const list = at(study, path);
    if (Array.isArray(list) && list.length > max) {
      errors.push({ path, message: `${list.length} ${what}: this page shows studies of at most ${max} ${what}` });
    }
  }
  const sections = at(study, 'track.sections');
  const repeats = at(study, 'track.repeats');
  if (Array.isArray(sections) && typeof repeats === 'number' && sections.length * repeats > MAX_TRACK_ZONES) {
    errors.push({
      path: 'track.repeats',
      message: `${repeats} repeats of ${sections.length} sections make ${sections.length * repeats} track zones: this page draws at most ${MAX_TRACK_ZONES}`,
    });
  }
  if (at(study, 'track.irregularities.kind') === 'measured') {
    errors.push({ path: 'track.irregularities.kind', message: MEASURED_MESSAGE });
  }
  return errors;
}

/** `pageLimitErrors` of a study text (none for text that is not JSON: the solver says why). */
export function pageLimitErrorsOf(text: string): FieldError[] {
  try {
    return pageLimitErrors(JSON.parse(text));
  } catch {
    return [];
  }
}
