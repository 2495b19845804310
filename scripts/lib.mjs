// Shared helpers of the build and test scripts: run a command with a visible heading, stop
// with a clear message when it fails, and find the repository's folders.
// Only Node built-ins here: these scripts run before `npm ci` has installed anything.

import { spawn, spawnSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

/** A step that failed: the scripts print its message and exit with status 1. */
export class StepError extends Error {}

/** Prints a step heading, so a long log shows where each stage begins. */
export function heading(text) {
  console.log(`\n=== ${text}`);
}

/** Prints the one-line reason of a failure and exits non-zero. */
export function fail(error) {
  const message = error instanceof StepError ? error.message : (error?.stack ?? String(error));
  console.error(`\n✗ ${message}`);
  process.exit(1);
}

/** Quotes a command line for display. */
function shown(command, args) {
  return [command, ...args].map((a) => (/[\s'"*]/.test(a) ? JSON.stringify(a) : a)).join(' ');
}

/**
 * Runs a command, streaming its output, and returns its captured stdout+stderr text when
 * `capture` is set. Throws StepError naming the command and exit status on failure.
 */
export function run(command, args, { env = {}, cwd = ROOT, capture = false, label } = {}) {
  const line = shown(command, args);
  console.log(`$ ${line}`);
  return new Promise((resolve, reject) => {
    const child = spawn(command, args, {
      cwd,
      env: { ...process.env, ...env },
      stdio: capture ? ['ignore', 'pipe', 'pipe'] : ['ignore', 'inherit', 'inherit'],
    });
    let text = '';
    if (capture) {
      child.stdout.on('data', (chunk) => {
        process.stdout.write(chunk);
        text += chunk;
      });
      child.stderr.on('data', (chunk) => {
        process.stderr.write(chunk);
        text += chunk;
      });
    }
    child.on('error', (error) =>
      reject(new StepError(`${label ?? line}: could not start ${command} (${error.message})`)),
    );
    child.on('close', (code, signal) => {
      if (code === 0) resolve(text);
      else
        reject(
          new StepError(
            `${label ?? 'command'} failed (${signal ? `signal ${signal}` : `exit status ${code}`}): ${line}`,
          ),
        );
    });
  });
}

/** Runs a command quietly and returns its trimmed stdout, or null when it cannot run. */
export function probe(command, args) {
  const result = spawnSync(command, args, { encoding: 'utf8', cwd: ROOT });
  if (result.error || result.status !== 0) return null;
  return result.stdout.trim();
}
