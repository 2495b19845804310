// The GLODS state of a shared run, rebuilt by replay (the link format: web/share.ts): GLODS is
// deterministic, so creating it from the run's configuration and telling each asked id the exact
// value the run told gives the run's state bit for bit. Every asked point is checked against the
// link's row of that id (x and f to the link's rounding, and the ids of each batch): a link that
// was altered, or made by a railopt whose GLODS asks other points, gives no state and a message,
// and the link's study and evaluations open as they are.

import { compactNumber, type SharedEvaluation, type SharedLink } from './share';
import type { GlodsApi } from './study-run';

export interface ReplayOutcome {
  /** state_json() after the replay, or null. */
  state: string | null;
  /** Why there is no state although the link has GLODS fields (or they were damaged), or null. */
  message: string | null;
}

/** Whether `value` (exact) rounds to `shown` as a link row writes it. */
function roundsTo(value: number, shown: number): boolean {
  const compact = compactNumber(value);
  const back = typeof compact === 'number' ? compact : compact === 'inf' ? Infinity : compact === '-inf' ? -Infinity : NaN;
  return Object.is(back, shown) || back === shown || (Number.isNaN(back) && Number.isNaN(shown));
}

/** Rebuilds the GLODS state of `link` with `api` (the page's wasm GLODS). Never throws. */
export function replaySharedState(api: Pick<GlodsApi, 'create'>, link: SharedLink): ReplayOutcome {
  if (link.glodsProblem) return { state: null, message: link.glodsProblem };
  if (link.glodsConfig === undefined || link.glodsF === undefined) return { state: null, message: null };
  const rows = (link.evaluations ?? []).filter((e) => e.role === 'glods');
  const values = link.glodsF;
  const fail = (why: string): ReplayOutcome => ({
    state: null,
    message: `its GLODS state cannot be rebuilt (${why}: the link is damaged or was made by another railopt version); the study and its evaluations are shown without it`,
  });
  if (values.length !== rows.length) return fail(`${values.length} GLODS values for ${rows.length} evaluations`);
  const order = new Map<number, number>();
  for (const [i, row] of rows.entries()) {
    if (row.id === null || order.has(row.id)) return fail(`GLODS evaluation ${i + 1} has no id of its own`);
    order.set(row.id, i);
  }
  let optimizer;
  try {
    optimizer = api.create(link.glodsConfig);
  } catch (error) {
    return fail(`its GLODS configuration is refused: ${error instanceof Error ? error.message : String(error)}`);
  }
  try {
    const changes = link.glodsBudgets ?? [];
    let change = 0;
    /** Applies the budget changes the run made once `told` values were told. */
    const changeBudget = (told: number) => {
      let changed = false;
      while (change < changes.length && changes[change]![0] === told) {
        optimizer.set_budget(changes[change]![1]);
        change += 1;
        changed = true;
      }
      return changed;
    };
    let told = 0;
    asking: while (told < rows.length) {
      changeBudget(told);
      if (change < changes.length && changes[change]![0] < told) return fail('its budget changes are out of order');
      if (optimizer.is_finished()) return fail(`GLODS ended after ${told} of the link's ${rows.length} evaluations`);
      const batch = optimizer.ask();
      const asked = new Map(batch.points.map((p) => [p.id, p.x] as const));
      // The link's rows of this batch, in the order the run told them.
      const inBatch: [SharedEvaluation, number][] = [];
      for (const [i, row] of rows.entries()) if (asked.has(row.id!)) inBatch.push([row, i]);
      if (inBatch.length === 0) return fail(`GLODS asks for evaluation${batch.points.length === 1 ? '' : 's'} ${batch.points.map((p) => `#${p.id}`).join(', ') || '(none)'}, the link has none of them`);
      for (const [row, i] of inBatch) {
        const x = asked.get(row.id!)!;
        if (x.length !== row.x.length || x.some((v, k) => !roundsTo(v, row.x[k]!))) return fail(`evaluation #${row.id} is not at the point GLODS asks for`);
        const f = values[i]!;
        if (!roundsTo(f, row.f) && !(row.failed !== null && Number.isNaN(f))) return fail(`the value of evaluation #${row.id} does not match its row`);
        optimizer.tell([{ id: row.id!, f: Number.isNaN(f) ? null : f }]);
        told += 1;
        // A budget changed on a resume mid-batch: change it here too and ask again (GLODS gives
        // the batch's untold points, as it gave them to the resumed run).
        if (changes[change]?.[0] === told && told < rows.length) continue asking;
      }
      if (inBatch.length < asked.size && told < rows.length) return fail(`the evaluations after #${inBatch.at(-1)![0].id} do not follow GLODS' batches`);
    }
    changeBudget(told);
    if (change < changes.length) return fail('it has budget changes after its last evaluation');
    return { state: optimizer.state_json(), message: null };
  } catch (error) {
    return fail(`GLODS refused the replay: ${error instanceof Error ? error.message : String(error)}`);
  } finally {
    try {
      optimizer.free();
    } catch {
      // already freed
    }
  }
}
