// Set-up shared by `npm start`, `npm run build` and `npm test`: installs only what is missing,
// so a second run costs a few version probes.
//   - the Rust target wasm32-unknown-unknown (rustup)
//   - wasm-bindgen-cli exactly WASM_BINDGEN_VERSION (the crate pins wasm-bindgen to it)
//   - the npm packages (npm ci) when node_modules is missing or older than package-lock.json
//   - Debian's chromium (apt-get), only for the browser tests, when /usr/bin/chromium is missing

import { createHash } from 'node:crypto';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { ROOT, StepError, heading, probe, run } from './lib.mjs';

export const WASM_BINDGEN_VERSION = '0.2.130';
export const CHROMIUM = '/usr/bin/chromium';
const WASM_TARGET = 'wasm32-unknown-unknown';
const LOCK = path.join(ROOT, 'package-lock.json');
const INSTALLED_STAMP = path.join(ROOT, 'node_modules', '.railopt-lock-sha256');

async function ensureRust() {
  if (probe('cargo', ['--version']) === null) {
    throw new StepError('cargo not found: install Rust (https://rustup.rs) and run this again');
  }
  const targets = probe('rustup', ['target', 'list', '--installed']);
  if (targets === null) {
    throw new StepError('rustup not found: the wasm32 target is installed through rustup');
  }
  if (targets.split('\n').includes(WASM_TARGET)) {
    console.log(`✓ Rust target ${WASM_TARGET}`);
  } else {
    await run('rustup', ['target', 'add', WASM_TARGET], { label: 'installing the wasm32 target' });
  }
}

async function ensureWasmBindgen() {
  const wanted = `wasm-bindgen ${WASM_BINDGEN_VERSION}`;
  const cli = probe('wasm-bindgen', ['--version']);
  const runner = probe('wasm-bindgen-test-runner', ['--version']);
  if (cli === wanted && runner !== null) {
    console.log(`✓ ${wanted} (with wasm-bindgen-test-runner)`);
    return;
  }
  console.log(`wasm-bindgen-cli: found ${cli ?? 'none'}, need ${WASM_BINDGEN_VERSION}`);
  // Not --locked: the lock file shipped with 0.2.130 does not build with this toolchain.
  await run('cargo', ['install', 'wasm-bindgen-cli', '--version', WASM_BINDGEN_VERSION, '--force'], {
    label: 'installing wasm-bindgen-cli',
  });
}

function lockDigest() {
  return createHash('sha256').update(readFileSync(LOCK)).digest('hex');
}

async function ensureNodeModules() {
  if (!existsSync(LOCK)) {
    await run('npm', ['install', '--no-audit', '--no-fund'], { label: 'npm install' });
  } else if (existsSync(INSTALLED_STAMP) && readFileSync(INSTALLED_STAMP, 'utf8') === lockDigest()) {
    console.log('✓ node_modules matches package-lock.json');
    return;
  } else {
    await run('npm', ['ci', '--no-audit', '--no-fund'], { label: 'npm ci' });
  }
  writeFileSync(INSTALLED_STAMP, lockDigest());
}

async function ensureChromium() {
  if (existsSync(CHROMIUM)) {
    console.log(`✓ ${CHROMIUM}`);
    return;
  }
  const asRoot = process.getuid?.() === 0;
  if (!asRoot && probe('sudo', ['-n', 'true']) === null) {
    throw new StepError(
      `${CHROMIUM} is missing and this user cannot install it: run "sudo apt-get install -y chromium"`,
    );
  }
  const sudo = asRoot ? [] : ['sudo', '-n'];
  const apt = (args) => {
    const [command, ...rest] = [...sudo, 'apt-get', ...args];
    return run(command, rest, { env: { DEBIAN_FRONTEND: 'noninteractive' }, label: 'installing chromium' });
  };
  await apt(['update']);
  await apt(['install', '-y', '--no-install-recommends', 'chromium']);
  if (!existsSync(CHROMIUM)) throw new StepError(`apt-get installed chromium but ${CHROMIUM} is absent`);
}

/** Installs what is missing. `browser`: also make sure Chromium is there (tests only). */
export async function setup({ browser = false } = {}) {
  heading('set-up: checking the tools');
  await ensureRust();
  await ensureWasmBindgen();
  await ensureNodeModules();
  if (browser) await ensureChromium();
}
