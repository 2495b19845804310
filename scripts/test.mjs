// `npm test`: set-up (with Chromium), then every test, in order, stopping at the first failure
// with the name of the stage and the command that failed:
//   1. cargo test --workspace                                  native Rust tests (not the Python
//                                                              extension: stage 6 builds it)
//   2. cargo test --target wasm32-unknown-unknown --test '*'   wasm-bindgen tests of crate/tests/ in Node
//   3. build: wasm (release) + page → dist/                    (the next two stages use it)
//   4. vitest (tests/unit)                                     TypeScript unit and property tests,
//                                                              and the worker code on the real wasm
//   5. vitest (tests/e2e)                                      the built page in headless Chromium
//   6. Python package: target/pyvenv, maturin develop,         the API against the CLI, and Ray
//      pytest python/tests                                     studies on a local 2-CPU cluster
// Ends with one line "tests: N passed, M failed" summed over all stages.
//
// Only crate/tests/ runs on wasm: the library's own #[test] unit tests and the binary are native
// code (clap, std::process) and stay in stage 1; integration tests that are native only start
// with #![cfg(not(target_arch = "wasm32"))] and compile to nothing on wasm32.

import { existsSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import path from 'node:path';
import { ROOT, StepError, fail, heading, run } from './lib.mjs';
import { build } from './build.mjs';
import { setup } from './setup.mjs';
import { buildPythonPackage, ensurePythonEnv, pythonTests } from './python.mjs';

const BIN = path.join(ROOT, 'node_modules', '.bin');
const totals = { passed: 0, failed: 0 };

/** Adds up pytest's last line: "N passed[, M failed]" (also "M failed, N passed"). */
function countPytest(output) {
  const last = output.trim().split('\n').pop() ?? '';
  totals.passed += Number(/(\d+) passed/.exec(last)?.[1] ?? 0);
  totals.failed += Number(/(\d+) failed/.exec(last)?.[1] ?? 0);
}

/** Adds up the "test result: ok. N passed; M failed" lines of cargo and wasm-bindgen-test-runner. */
function countCargo(output) {
  for (const match of output.matchAll(/test result: \w+\. (\d+) passed; (\d+) failed/g)) {
    totals.passed += Number(match[1]);
    totals.failed += Number(match[2]);
  }
}

async function vitest(config, label) {
  const report = path.join(ROOT, 'node_modules', '.cache', `vitest-${label}.json`);
  rmSync(report, { force: true });
  const args = ['run', '--config', config, '--reporter=default', '--reporter=json', `--outputFile.json=${report}`];
  try {
    await run(path.join(BIN, 'vitest'), args, { label: `${label} tests`, env: { NO_COLOR: '1' } });
  } finally {
    if (existsSync(report)) {
      const { numPassedTests, numFailedTests } = JSON.parse(readFileSync(report, 'utf8'));
      totals.passed += numPassedTests;
      totals.failed += numFailedTests;
    }
  }
}

function wasmTestFiles() {
  const dir = path.join(ROOT, 'crate', 'tests');
  return existsSync(dir) ? readdirSync(dir).filter((name) => name.endsWith('.rs')) : [];
}

async function main() {
  const started = Date.now();
  await setup({ browser: true });

  heading('1/6 native Rust tests: cargo test --workspace --exclude railopt-python');
  countCargo(await run('cargo', ['test', '--workspace', '--exclude', 'railopt-python'], { capture: true, label: 'native Rust tests' }));

  heading('2/6 wasm-bindgen tests in Node (crate/tests/ on wasm32)');
  if (wasmTestFiles().length === 0) {
    throw new StepError('no integration tests in crate/tests/: the wasm stage would test nothing');
  }
  countCargo(
    await run('cargo', ['test', '--target', 'wasm32-unknown-unknown', '-p', 'railopt', '--test', '*'], {
      capture: true,
      env: { CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER: 'wasm-bindgen-test-runner' },
      label: 'wasm-bindgen tests',
    }),
  );

  heading('3/6 build the wasm and the page');
  await build();

  heading('4/6 TypeScript unit tests (vitest, tests/unit)');
  await vitest('vitest.config.ts', 'unit');

  heading('5/6 browser end-to-end tests (headless Chromium, tests/e2e)');
  await vitest('vitest.e2e.config.ts', 'e2e');

  heading('6/6 Python package: maturin develop into target/pyvenv, pytest python/tests (with Ray)');
  await ensurePythonEnv();
  await buildPythonPackage();
  countPytest(await pythonTests());

  const minutes = ((Date.now() - started) / 60000).toFixed(1);
  console.log(`\n✓ all stages passed in ${minutes} min`);
  console.log(`tests: ${totals.passed} passed, ${totals.failed} failed`);
  if (totals.failed > 0) throw new StepError(`${totals.failed} tests failed`);
}

main().catch(fail);
