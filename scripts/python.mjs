#!/usr/bin/env node
// Runs the project's Python (ingest, pytest) inside ./.venv, creating it with numpy and pytest when
// missing, so a fresh machine needs nothing but python3. Arguments are passed to the venv's python.
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const venv = join(root, '.venv');
const py = join(venv, 'bin', 'python');

function run(cmd, args) {
  const r = spawnSync(cmd, args, { stdio: 'inherit', cwd: root });
  if (r.error) throw r.error;
  return r.status ?? 1;
}

export function ensureVenv() {
  const ok = existsSync(py) &&
    spawnSync(py, ['-c', 'import numpy, pytest'], { cwd: root, stdio: 'ignore' }).status === 0;
  if (ok) return;
  console.log('[python] creating .venv with numpy and pytest …');
  if (!existsSync(py) && run('python3', ['-m', 'venv', venv]) !== 0) throw new Error('python3 -m venv failed');
  if (run(py, ['-m', 'pip', 'install', '--quiet', '--disable-pip-version-check', 'numpy', 'pytest']) !== 0)
    throw new Error('pip install numpy pytest failed');
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  ensureVenv();
  process.exit(run(py, process.argv.slice(2)));
}
