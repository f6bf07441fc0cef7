// Prototype, not in the engine: re-rank each hand's k-NN candidates by the head-height difference as well as the
// feature distance, d' = sqrt(d² + (λ·Δh)²), Δh = user head y (at database scale) − the window's head y, from 6k
// candidates. Measures what a head-height term in the matching would gain (docs/evaluation.md).
//   npm run build:node && PARAMS='{}' SPLIT=tune node eval/experiments/head-height.mjs [MOTIONDB_DIR] [λ,λ,…]
import { readFileSync } from 'node:fs';
import { readMotionDatabase } from '../../.build/src/engine/motiondb.js';
import { runEvaluation } from '../../.build/eval/runner.js';
import { segmentFilterFor } from '../../.build/eval/split.js';
const dir = process.argv[2] ?? new URL('../../public/motiondb', import.meta.url).pathname;
const lambdas = (process.argv[3] ?? '0,10,20,40').split(',').map(Number);
const dbs = ['basketball', 'boxing', 'running'].map((n) => { const db = readMotionDatabase(new Uint8Array(readFileSync(`${dir}/${n}.cmdb`))); return { name: n, activity: n, db }; });
let userHeadY = 0, lambda = 0;
// Patch createEngine's accentuator per db: wrap rebuild so new indexes get wrapped.
import * as acc from '../../.build/src/engine/accentuate.js';
const proto = acc.Accentuator.prototype;
const origRebuild = proto.rebuild, origSolve = proto.solve;
proto.rebuild = function (keep, backend) {
  origRebuild.call(this, keep, backend);
  const db = this.db, self = this;
  for (const key of ['indexL', 'indexR']) {
    const idx = this[key]; const q0 = idx.query.bind(idx);
    const rows = new Int32Array(64), dist = new Float32Array(64);
    this[key] = { backend: idx.backend, rows: idx.rows, exact: idx.exact, query(q, k, maxDist, outRows, outDist) {
      if (lambda === 0) return q0(q, k, maxDist, outRows, outDist);
      const K = Math.min(64, 6 * k); const n = q0(q, K, maxDist, rows, dist);
      const toDb = self.refHeight / self.body.height; const uy = userHeadY * toDb;
      const cand = [];
      for (let i = 0; i < n; i++) { const w = rows[i]; const r = db.meta.clips[db.windowClip[w]].poseOffset + db.windowFrame[w]; const dh = uy - db.head[r * 7 + 1]; cand.push([Math.sqrt(dist[i] ** 2 + (lambda * dh) ** 2), w]); }
      cand.sort((a, b) => a[0] - b[0]); const m = Math.min(k, cand.length);
      for (let i = 0; i < m; i++) { outRows[i] = cand[i][1]; outDist[i] = cand[i][0]; } return m; } };
  }
};
proto.solve = function (input, out) { userHeadY = input[2]; return origSolve.call(this, input, out); };
for (const l of lambdas) {
  lambda = l;
  const r = runEvaluation({ databases: dbs, conditions: ['coolmoves'], protocols: ['crossTrial', 'crossSubject'], params: JSON.parse(process.env.PARAMS ?? '{}'), segmentFilter: segmentFilterFor(process.env.SPLIT ?? 'all') });
  const row = (p) => { const m = r.conditions.coolmoves[p]; return `${m.fullCm.toFixed(2)} (lower ${m.lowerCm.toFixed(2)}) [${Object.entries(r.activities).map(([a, x]) => `${a} ${x.conditions.coolmoves?.[p]?.fullCm?.toFixed(2) ?? '—'}`).join(', ')}] jit× ${(m.jitter / m.gtJitter).toFixed(2)}`; };
  console.log(`lambda ${l}: CT ${row('crossTrial')} | CS ${row('crossSubject')}`);
}
