#!/usr/bin/env node
// `npm test`: every check the project has, in order of speed, stopping at the first failure.
//   node scripts/test.mjs            type check, Vitest, pytest, browser end-to-end
//   node scripts/test.mjs --only e2e just the browser suite (npm run test:e2e)
import { spawnSync } from 'node:child_process';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ensureVenv } from './python.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const bin = (n) => join(root, 'node_modules', '.bin', n);
const steps = {
  types: () => [bin('tsc'), ['--noEmit', '-p', 'tsconfig.json']],
  unit: () => [bin('vitest'), ['run']],
  python: () => { ensureVenv(); return [join(root, '.venv', 'bin', 'python'), ['-m', 'pytest', '-q', 'ingest/tests']]; },
  e2e: () => [bin('vitest'), ['run', '--config', 'tests/e2e/vitest.e2e.config.ts']],
};
const onlyAt = process.argv.indexOf('--only');
const names = onlyAt >= 0 ? process.argv[onlyAt + 1].split(',') : Object.keys(steps);
for (const name of names) {
  if (!steps[name]) { console.error(`unknown step ${name}; steps: ${Object.keys(steps).join(', ')}`); process.exit(2); }
  const t0 = Date.now();
  console.log(`\n=== ${name} ===`);
  const [cmd, args] = steps[name]();
  const r = spawnSync(cmd, args, { stdio: 'inherit', cwd: root });
  const s = ((Date.now() - t0) / 1000).toFixed(1);
  if (r.status !== 0) { console.error(`\n✗ ${name} failed after ${s} s`); process.exit(r.status ?? 1); }
  console.log(`✓ ${name} (${s} s)`);
}
