// Browser end-to-end tests (tests/e2e): the built dist/ served on 127.0.0.1, driven in headless
// Debian Chromium through playwright-core. One file at a time: the machine has 2 cores.
import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['tests/e2e/**/*.test.ts'],
    environment: 'node',
    testTimeout: 60_000,
    hookTimeout: 60_000,
    fileParallelism: false,
  },
});
