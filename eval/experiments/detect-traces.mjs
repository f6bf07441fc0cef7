// Prototype: records, per frame of every held-out replay of eval/detect.ts (device input), each activity
// engine's match statistics, so detector variants can be compared offline on the tuning side.
//   npm run build:node && node eval/experiments/detect-traces.mjs OUT.json [tune|holdout|all] [truth]
// The split side follows eval/detect.ts (splitSide): on 'tune' only tune frames are replayed and no database
// searches an untuned window (a tune half of a one-trial-per-subject activity against the other subject's
// tune windows); 'all' (the default) replays everything, each replay tagged with the side it belongs to.
// Writes OUT.json (per frame, database and hand: the k matches' mean and nearest shared-metric distance, and
// the search's own), OUT.groups.f32 (per match: the squared shared distance of each feature group) and
// OUT.coher.f32 (per hand: whether the matches continue the last frame's); eval/experiments/detect-sim.py
// reads them.
import { writeFileSync } from 'node:fs';
import { loadDatabases, extrasLoader, ROOT } from '../../.build/eval/cli.js';
import { createEngine } from '../../.build/src/engine/session.js';
import { AutoSolver } from '../../.build/src/engine/auto.js';
import { crossTrialFolds } from '../../.build/eval/folds.js';
import { splitSide } from '../../.build/eval/split.js';
import { DEFAULT_DEVICE, deviceRecording } from '../../.build/eval/device.js';
import { recordSegment } from '../../.build/eval/replay.js';
import { userBody } from '../../.build/eval/runner.js';
import { INPUT_FLOATS } from '../../.build/src/engine/types.js';
import { POSE_FLOATS } from '../../.build/src/engine/skeleton.js';
import { join } from 'node:path';

const out = process.argv[2], split = ['tune', 'holdout', 'all'].includes(process.argv[3]) ? process.argv[3] : 'all';
const truthInput = process.argv.includes('truth');
const dbs = loadDatabases({ dbs: [], motiondb: join(ROOT, 'public', 'motiondb') });
const extras = extrasLoader();
const record = truthInput ? (d, seg) => ({ rec: recordSegment(d.db, seg) }) : (d, seg) => { const r = deviceRecording(d.db, extras(d), seg, DEFAULT_DEVICE); return { rec: r, body: r.calibration.body }; };
const sessions = dbs.map((d) => createEngine(d.db, {}));
const auto = new AutoSolver(dbs.map((d, i) => ({ name: d.activity, session: sessions[i] })));
const tuneSide = splitSide('tune');
const tune = (d, _fold, seg) => tuneSide.segments(d.db, d.activity, [seg]).length > 0;
const sideOf = splitSide(split);
const base = dbs.map((d) => sideOf.searchable(d.db, d.activity, null));
base.forEach((m, i) => { if (m) sessions[i].keepWindows(m); });
const n = dbs.length, S = 8; // per db: per hand [sharedMean, sharedMin, ownMean, ownMin]
const K = 20, G = 3; // groups: positions, velocities, accelerations (27 dims each)
const groupRows = [], coherRows = [];
const prevRows = dbs.map(() => [new Int32Array(K).fill(-1), new Int32Array(K).fill(-1)]), prevN = dbs.map(() => [0, 0]);
// Continuation: this frame's match w continues last frame's match v (same clip and speed, frame advanced by 0 … 2 strides).
function continues(db, v, w) { return db.windowClip[v] === db.windowClip[w] && db.windowAug[v] === db.windowAug[w] && db.windowFrame[w] - db.windowFrame[v] >= 0 && db.windowFrame[w] - db.windowFrame[v] <= 2 * db.meta.strideFrames * Math.max(1, db.windowAug[w]); }
function coherence(acc, j, out) {
  for (let h = 0; h < 2; h++) {
    const m = acc.matches[h], rows = acc.rows[h], pr = prevRows[j][h], pn = prevN[j][h];
    let nearest = NaN, frac = NaN;
    if (m > 0 && pn > 0) {
      // nearest: this frame's nearest shared-metric match is not known here; use the search's first (its own nearest)
      nearest = 0; for (let q = 0; q < pn; q++) if (continues(acc.db, pr[q], rows[0])) { nearest = 1; break; }
      let c = 0; for (let k = 0; k < m; k++) { for (let q = 0; q < pn; q++) if (continues(acc.db, pr[q], rows[k])) { c++; break; } } frac = c / m;
    }
    out[(j * 2 + h) * 2] = nearest; out[(j * 2 + h) * 2 + 1] = frac;
    for (let k = 0; k < m; k++) pr[k] = rows[k]; prevN[j][h] = m;
  }
}
const scale = auto.detector.scale ?? auto.detector['scale'];
function groups(acc, j, out) {
  const live = acc.featuriser.output, invUser = 1 / acc.body.height, invDb = 1 / acc.refHeight;
  for (let h = 0; h < 2; h++) {
    const m = acc.matches[h], win = h === 0 ? live.left : live.right, hand = h === 0 ? acc.db.left : acc.db.right;
    const d = hand.dims, feats = hand.features, off = hand.offset, sc = hand.scale;
    for (let k = 0; k < K; k++) {
      const at = ((j * 2 + h) * K + k) * G;
      if (k >= m) { out[at] = out[at + 1] = out[at + 2] = NaN; continue; }
      const r = acc.rows[h][k] * d;
      for (let g = 0; g < G; g++) {
        let sum = 0;
        for (let i = 27 * g; i < 27 * g + 27; i++) { const c = scale[i], si = sc[i]; if (!(c > 0 && c < Infinity) || !(si < Infinity)) continue; const e = (win.raw[i] * invUser - (feats[r + i] * si + off[i]) * invDb) / c; sum += e * e; }
        out[at + g] = sum;
      }
    }
  }
}
function stats(acc, o, row) {
  const live = acc.featuriser.output, invUser = 1 / acc.body.height, invDb = 1 / acc.refHeight;
  for (let h = 0; h < 2; h++) {
    const m = acc.matches[h];
    if (m === 0) { for (let j = 0; j < 4; j++) row[o + 4 * h + j] = NaN; continue; }
    const win = h === 0 ? live.left : live.right, hand = h === 0 ? acc.db.left : acc.db.right;
    const d = hand.dims, feats = hand.features, off = hand.offset, sc = hand.scale;
    let mean = 0, min = Infinity, om = 0, omin = Infinity;
    for (let k = 0; k < m; k++) {
      const r = acc.rows[h][k] * d; let sum = 0;
      for (let i = 0; i < 81; i++) { const c = scale[i], si = sc[i]; if (!(c > 0 && c < Infinity) || !(si < Infinity)) continue; const e = (win.raw[i] * invUser - (feats[r + i] * si + off[i]) * invDb) / c; sum += e * e; }
      const x = Math.sqrt(sum); mean += x / m; if (x < min) min = x;
      const y = acc.dist[h][k]; om += y / m; if (y < omin) omin = y;
    }
    row[o + 4 * h] = mean; row[o + 4 * h + 1] = min; row[o + 4 * h + 2] = om; row[o + 4 * h + 3] = omin;
  }
}
const replays = [];
const pose = new Float32Array(POSE_FLOATS);
dbs.forEach((d, i) => {
  for (const fold of crossTrialFolds(d.db)) {
    const segs = sideOf.segments(d.db, d.activity, fold.segments);
    const mask = sideOf.foldSearchable(d.db, d.activity, fold);
    if (segs.length === 0 || (mask && !mask.some((k) => k))) continue;
    sessions[i].keepWindows(mask);
    const side = split !== 'all' ? split : segs.some((s) => tune(d, fold, s)) ? 'tune' : 'holdout';
    const recs = segs.map((s) => record(d, s));
    auto.setBody(recs[0].body ?? userBody(d.db, fold.subject));
    const frames = [];
    for (const { rec } of recs) {
      auto.reset();
      for (const p of prevN) { p[0] = 0; p[1] = 0; }
      for (let t = 0; t < rec.frames; t++) {
        auto.solve(rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), pose);
        const row = new Array(n * S);
        sessions.forEach((s, j) => stats(s.accentuator, j * S, row));
        frames.push(row.map((x) => (Number.isFinite(x) ? +x.toFixed(5) : null)));
        const gr = new Float32Array(n * 2 * K * G);
        sessions.forEach((s, j) => groups(s.accentuator, j, gr));
        groupRows.push(gr);
        const co = new Float32Array(n * 4);
        sessions.forEach((s, j) => coherence(s.accentuator, j, co));
        coherRows.push(co);
      }
      frames.push('reset');
    }
    sessions[i].keepWindows(base[i]);
    replays.push({ activity: i, name: `${d.name} ${fold.name}`, side, frames });
    console.log(`${d.name} ${fold.name} ${side} ${frames.length}`);
  }
});
writeFileSync(out, JSON.stringify({ activities: dbs.map((d) => d.activity), S, replays }));
// Per frame (the frames of the JSON in order, resets left out): n × 2 hands × K matches × G groups, float32.
const all = new Float32Array(groupRows.length * n * 2 * K * G);
groupRows.forEach((r, i) => all.set(r, i * r.length));
writeFileSync(out.replace(/\.json$/, '.groups.f32'), Buffer.from(all.buffer));
const co = new Float32Array(coherRows.length * n * 4);
coherRows.forEach((r, i) => co.set(r, i * r.length));
writeFileSync(out.replace(/\.json$/, '.coher.f32'), Buffer.from(co.buffer));
