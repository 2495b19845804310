// The GLODS configuration a study run creates its optimiser from: the study's configuration with
// the run's budget and poll batch. Kept apart from web/study-run.ts (which loads the wasm) so that
// the share-link code, which also runs in workers, can write it into a link.

import type { StudyDesign } from '../worker/protocol';

/** The GLODS configuration of a run: the study's, with the run's budget and poll batch. */
export function runConfig(design: StudyDesign, settings: { budget: number; pollBatch: number }): string {
  const config: Record<string, unknown> = { ...design.glods_config, budget: settings.budget };
  if (settings.pollBatch > 0) {
    config.polling = { mode: 'complete' };
    config.min_poll_batch = settings.pollBatch;
  }
  return JSON.stringify(config);
}
