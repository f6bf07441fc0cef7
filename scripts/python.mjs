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

// Pinned so that `npm run ingest -- --check` (byte-identical databases) means the same on every machine:
// the PCA's last bits depend on numpy's linear algebra.
const PINNED = ['numpy==2.4.6', 'pytest==9.2.0'];

export function ensureVenv() {
  const ok = existsSync(py) &&
    spawnSync(py, ['-c', 'import numpy, pytest, sys; sys.exit(numpy.__version__ != "2.4.6")'], { cwd: root, stdio: 'ignore' }).status === 0;
  if (ok) return;
  console.log('[python] creating .venv with numpy and pytest …');
  if (!existsSync(py) && run('python3', ['-m', 'venv', venv]) !== 0) throw new Error('python3 -m venv failed');
  if (run(py, ['-m', 'pip', 'install', '--quiet', '--disable-pip-version-check', ...PINNED]) !== 0)
    throw new Error('pip install numpy pytest failed');
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  ensureVenv();
  process.exit(run(py, process.argv.slice(2)));
}
