// The Python package (python/): a virtual environment in target/pyvenv with the pinned test
// requirements (python/requirements-test.txt, from PyPI; installed again only when that file
// changes), the package built into it with maturin (dev profile, so it reuses the crate
// artifacts of the native test stage), and its tests (pytest python/tests, which compare
// against target/debug/railopt and start a 2-CPU Ray head node of their own).

import { createHash } from 'node:crypto';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { ROOT, StepError, probe, run } from './lib.mjs';

const VENV = path.join(ROOT, 'target', 'pyvenv');
const BIN = path.join(VENV, 'bin');
const REQUIREMENTS = path.join(ROOT, 'python', 'requirements-test.txt');
const STAMP = path.join(VENV, '.railopt-requirements-sha256');

function digest() {
  return createHash('sha256').update(readFileSync(REQUIREMENTS)).digest('hex');
}

/** Creates target/pyvenv and installs the requirements when missing or changed. */
export async function ensurePythonEnv() {
  const python = probe('python3', ['--version']);
  if (python === null) throw new StepError('python3 not found: the Python package needs Python ≥ 3.9');
  if (!existsSync(path.join(BIN, 'python'))) {
    await run('python3', ['-m', 'venv', VENV], { label: 'creating target/pyvenv' });
  }
  if (existsSync(STAMP) && readFileSync(STAMP, 'utf8') === digest()) {
    console.log('✓ target/pyvenv matches python/requirements-test.txt');
    return;
  }
  await run(path.join(BIN, 'pip'), ['install', '--quiet', '--disable-pip-version-check', '-r', REQUIREMENTS], {
    label: 'pip install (python/requirements-test.txt)',
  });
  writeFileSync(STAMP, digest());
}

/** maturin develop: the extension built and the package installed (editable) into target/pyvenv. */
export async function buildPythonPackage() {
  await run(path.join(BIN, 'maturin'), ['develop', '--quiet'], {
    cwd: path.join(ROOT, 'python'),
    env: { VIRTUAL_ENV: VENV, PATH: `${BIN}:${process.env.PATH}` },
    label: 'maturin develop',
  });
}

/** pytest python/tests; returns its output (the caller counts "N passed"). */
export function pythonTests() {
  return run(path.join(BIN, 'python'), ['-m', 'pytest', 'python/tests', '-q', '-p', 'no:cacheprovider'], {
    capture: true,
    env: { VIRTUAL_ENV: VENV, PATH: `${BIN}:${process.env.PATH}`, RAY_USAGE_STATS_ENABLED: '0' },
    label: 'Python package tests',
  });
}
