// Opening a study link, all of it in a worker (web/link-open.ts starts a worker of its own for
// each link and stops it after a time limit): the fragment is decoded (web/share.ts, bounded
// inflation), the study checked against what the page can show (web/study-limits.ts, which also
// refuses `kind: measured`), validated by the solver, its design read, and its track built once,
// so that nothing the page does next with it can fail or take long where the first try did not.
// Never throws: every failure is `{ ok: false, message, errors }`.

import { MAX_LINK_EVALUATIONS, checkEvaluations, decodeShare, type SharedLink } from '../web/share';
import { MAX_TRACK_ZONES, pageLimitErrors } from '../web/study-limits';
import type { FieldError, StudyDesign } from './protocol';
import type { SolverApi } from './dispatch';

export type OpenedLink =
  | {
      ok: true;
      link: SharedLink;
      design: StudyDesign;
      /** Why the link's evaluations cannot be shown with the study (they are left out), or null. */
      evaluationsProblem: string | null;
    }
  | { ok: false; message: string; errors: FieldError[] };

type Solver = Pick<SolverApi, 'validate_study' | 'study_design' | 'track_summary'>;

function messageOf(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

export function openLink(solver: Solver, fragment: string): OpenedLink {
  try {
    const decoded = decodeShare(fragment);
    if (!decoded.ok) return { ok: false, message: decoded.error.message, errors: [] };
    const { link } = decoded;
    // decodeShare has parsed it already: it is a JSON object.
    const limits = pageLimitErrors(JSON.parse(link.study));
    if (limits.length > 0) {
      const measured = limits.find((e) => e.path === 'track.irregularities.kind');
      const message = measured ? measured.message : `the study is larger than this page can show (${limits.map((e) => `${e.path}: ${e.message}`).join('; ')})`;
      return { ok: false, message, errors: limits };
    }
    const errors = solver.validate_study(link.study);
    if (errors.length > 0) {
      return { ok: false, message: `the study in it is not a valid study (${errors.length} error${errors.length > 1 ? 's' : ''})`, errors };
    }
    const design = solver.study_design(link.study);
    const summary = solver.track_summary(link.study);
    const zones = Array.isArray(summary.zones) ? summary.zones.length : 0;
    if (zones > MAX_TRACK_ZONES) {
      return { ok: false, message: `its track has ${zones} zones, more than the ${MAX_TRACK_ZONES} this page draws`, errors: [] };
    }
    const count = link.evaluations?.length ?? 0;
    if (count > MAX_LINK_EVALUATIONS) {
      delete link.evaluations;
      return {
        ok: true,
        link,
        design,
        evaluationsProblem: `the link holds ${count} evaluations, this page takes at most ${MAX_LINK_EVALUATIONS} from a link`,
      };
    }
    const mismatch = link.evaluations ? checkEvaluations(link, design) : null;
    return { ok: true, link, design, evaluationsProblem: mismatch ? mismatch.message : null };
  } catch (error) {
    return { ok: false, message: `the study in it cannot be opened (${messageOf(error)})`, errors: [] };
  }
}
