// `node .build/bench/search-main.js [--db name,…] [--k 5,10] [--folds 4] [--hand left,right] [--synthetic] [--json]`
// Runs benchSearch on every database listed in public/motiondb/index.json (or a synthetic one when none is
// shipped, or with --synthetic) and prints one table per database, hand and k — the numbers in docs/search.md.
import { existsSync, readFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import os from 'node:os';
import type { HandFeatures } from '../src/engine/dbtypes.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { syntheticDatabase } from '../src/engine/search/synthetic.ts';
import { loadGc } from '../src/engine/search/gc.ts';
import { benchSearchFolds, formatTable, leaveOneGroupOut, type BenchRow } from './search.ts';

interface Source { name: string; hands: Array<{ hand: string; features: HandFeatures }>; rowGroup: Int32Array; groups: number; isQuery: (r: number) => boolean }

function arg(name: string): string | undefined {
  const i = process.argv.indexOf(`--${name}`);
  return i >= 0 ? process.argv[i + 1] : undefined;
}

function loadSources(root: string): Source[] {
  const indexPath = join(root, 'public', 'motiondb', 'index.json');
  const wanted = arg('db')?.split(',');
  if (process.argv.includes('--synthetic') || !existsSync(indexPath)) {
    const s = syntheticDatabase({ seed: 7, clips: 16, seconds: 20, stride: 4 });
    return [{ name: 'synthetic', hands: [{ hand: 'left', features: s.features }], rowGroup: s.rowClip, groups: s.clips, isQuery: (r) => s.rowAug[r] === 1 }];
  }
  const index = JSON.parse(readFileSync(indexPath, 'utf8')) as { databases: Array<{ name: string; file: string }> };
  const sources: Source[] = [];
  for (const entry of index.databases) {
    if (wanted !== undefined && !wanted.includes(entry.name)) continue;
    const db = readMotionDatabase(readFileSync(join(root, 'public', 'motiondb', entry.file)));
    // Group by trial: a trial split into several clips is held out as a whole. A single-trial database
    // (boxing) is split into the first and second half of each clip instead.
    const trials = new Map<string, number>();
    const clipTrial = db.meta.clips.map((c) => { if (!trials.has(c.trial)) trials.set(c.trial, trials.size); return trials.get(c.trial)!; });
    const halves = trials.size === 1;
    const rowGroup = halves
      ? Int32Array.from(db.windowFrame, (f, r) => (f < db.meta.clips[db.windowClip[r]].frames / 2 ? 0 : 1))
      : Int32Array.from(db.windowClip, (c) => clipTrial[c]);
    sources.push({
      name: entry.name + (halves ? ' (halves)' : ''), hands: [{ hand: 'left', features: db.left }, { hand: 'right', features: db.right }],
      rowGroup, groups: halves ? 2 : trials.size, isQuery: (r) => db.windowAug[r] === 1,
    });
  }
  return sources;
}

/** Up to `count` groups spread evenly over 0 … groups−1 (deterministic). */
function pickGroups(groups: number, count: number): number[] {
  if (groups <= count) return Array.from({ length: groups }, (_, i) => i);
  return Array.from({ length: count }, (_, i) => Math.floor(((i + 0.5) * groups) / count));
}

async function main(): Promise<void> {
  const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
  const ks = (arg('k') ?? '5,10').split(',').map(Number);
  const folds = Number(arg('folds') ?? 4);
  const hands = arg('hand')?.split(',');
  const gc = await loadGc();
  console.log(`# search benchmark — ${os.cpus()[0]?.model ?? 'cpu'} × ${os.cpus().length}, Node ${process.version}, ${new Date().toISOString()}`);
  const all: Array<{ db: string; hand: string; k: number; n: number; queries: number; rows: BenchRow[] }> = [];
  for (const src of loadSources(root)) {
    const groups = pickGroups(src.groups, folds);
    for (const { hand, features } of src.hands) {
      if (hands !== undefined && !hands.includes(hand)) continue;
      const fs = leaveOneGroupOut(features, src.rowGroup, groups, src.isQuery);
      const n = Math.round(fs.reduce((s, f) => s + f.features.n, 0) / fs.length);
      const q = fs.reduce((s, f) => s + f.queries.length / features.dims, 0);
      for (const k of ks) {
        const rows = benchSearchFolds(fs, k, { gc: gc ?? undefined });
        all.push({ db: src.name, hand, k, n, queries: q, rows });
        console.log(`\n## ${src.name}, ${hand} hand, k = ${k}: ${features.n} windows (index ≈ ${n} rows per fold), ${groups.length} held-out trials, ${q} queries, PCA ${features.pcaDims}`);
        console.log(formatTable(rows));
      }
    }
  }
  if (process.argv.includes('--json')) console.log(JSON.stringify(all));
}

main().catch((e) => { console.error(e); process.exit(1); });
