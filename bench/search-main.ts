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
  const hands = arg('hand')?.split(',') ?? ['left', 'right'];
  // Both hands' folds in one measurement by default (one row per database, k and backend); --separate-hands
  // gives one table per hand.
  const separate = process.argv.includes('--separate-hands');
  const budgetMs = Number(arg('budget') ?? 4000);
  const gc = await loadGc();
  console.log(`# search benchmark — ${os.cpus()[0]?.model ?? 'cpu'} × ${os.cpus().length}, Node ${process.version}, ${new Date().toISOString()}`);
  console.log(`# leave-one-trial-out (halves for single-trial databases), up to ${folds} held-out trials per database, queries = their un-augmented windows, maxDist = ∞`);
  const all: Array<{ db: string; hand: string; k: number; windows: number; indexRows: number; queries: number; rows: BenchRow[] }> = [];
  const summary: string[] = [];
  for (const src of loadSources(root)) {
    const groups = pickGroups(src.groups, folds);
    const sets = src.hands.filter((h) => hands.includes(h.hand)).map((h) => ({ hand: h.hand, windows: h.features.n, folds: leaveOneGroupOut(h.features, src.rowGroup, groups, src.isQuery) }));
    const runs = separate ? sets.map((s) => [s]) : [sets];
    for (const run of runs) {
      const fs = run.flatMap((s) => s.folds);
      if (fs.length === 0 || fs.every((f) => f.queries.length === 0 || f.features.n === 0)) continue;
      const dims = fs[0].features.dims;
      const indexRows = Math.round(fs.reduce((s, f) => s + f.features.n, 0) / fs.length);
      const q = fs.reduce((s, f) => s + f.queries.length / dims, 0);
      const hand = run.map((s) => s.hand).join('+');
      for (const k of ks) {
        const rows = benchSearchFolds(fs, k, { gc: gc ?? undefined, budgetMs });
        all.push({ db: src.name, hand, k, windows: run[0].windows, indexRows, queries: q, rows });
        console.log(`\n## ${src.name}, ${hand}, k = ${k}: ${run[0].windows} windows, index ≈ ${indexRows} rows per fold, ${groups.length} held-out groups, ${q} queries`);
        console.log(formatTable(rows));
        for (const r of rows) {
          summary.push(`| ${src.name} | ${hand} | ${indexRows} | ${k} | ${r.label} | ${r.buildMs.toFixed(1)} | ${r.medianUs.toFixed(1)} | ${r.p99Us.toFixed(0)} | ${r.p99BestUs.toFixed(0)} | ${r.recall.toFixed(3)} | ${r.speedupVsBrute.toFixed(2)}× | ${r.heapBytesPerQuery === null ? '–' : r.heapBytesPerQuery.toFixed(0)} |`);
        }
      }
    }
  }
  if (process.argv.includes('--markdown')) {
    console.log('\n| database | hands | index rows | k | backend | build ms | median µs | p99 µs | p99 best-of-reps µs | recall@k | speed-up | alloc B/query |');
    console.log('|---|---|--:|--:|---|--:|--:|--:|--:|--:|--:|--:|');
    for (const line of summary) console.log(line);
  }
  if (process.argv.includes('--json')) console.log(JSON.stringify(all));
}

main().catch((e) => { console.error(e); process.exit(1); });
