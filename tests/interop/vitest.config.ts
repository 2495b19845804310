// Files written by the Python package (python/railopt) read by the page's own code: run from
// python/tests/test_ray.py with RAILOPT_RESULTS_JSON set, not by the unit stage.
import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['tests/interop/**/*.test.ts'],
    environment: 'node',
  },
});
