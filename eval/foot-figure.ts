// Before/after figure of the feet (engine/foot-lock.ts, accentuate.ts smoothLegPull): one held-out clip replayed
// with the first foot lock's parameters (BEFORE) and with today's defaults, the left ankle's horizontal path over
// time against the ground truth's, the frames today's lock held shaded; the caption gives each one's skate and
// the lock-off skate. Writes docs/results/foot-trajectory.svg.
//
//   npm run -s build:node && node .build/eval/foot-figure.js [--db boxing] [--clip 0] [--seconds 6]
import { readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import type { AccentParams } from '../src/engine/accentuate.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { FOOT_LOCKED_L } from '../src/engine/foot-lock.ts';
import { recordSegment, solveRecording } from './replay.ts';
import { escapeXml } from './charts.ts';

const ROOT = resolve(import.meta.dirname, '..', '..');
const arg = (name: string, dflt: string) => { const i = process.argv.indexOf(`--${name}`); return i > 0 ? process.argv[i + 1] : dflt; };
const dbName = arg('db', 'boxing'), clip = Number(arg('clip', '0')), seconds = Number(arg('seconds', '6'));
/** The first foot lock (issue 11's first cut): a 10 cm release radius, no reach release, the legs pulled onto the blend like the rest. */
const BEFORE: Partial<AccentParams> = { footReleaseDistance: 0.1, footReleaseReach: Infinity, smoothLegPull: 1 };

const db = readMotionDatabase(readFileSync(join(ROOT, 'public', 'motiondb', `${dbName}.cmdb`)));
const c = db.meta.clips[clip];
const rec = recordSegment(db, { clip, start: 0, end: Math.min(c.frames, Math.round(seconds * 90)) });
const run = (params: Partial<AccentParams>) => {
  const e = createEngine(db, { params });
  e.excludeClip(clip); // the clip is held out: none of its windows can be matched
  e.setBody({ height: db.meta.subjects[c.subject].height, armSpan: 0 });
  return solveRecording(e, rec);
};
const off = run({ footLock: false }), before = run(BEFORE), on = run({});
const a = 3 * J.leftFoot, F = rec.frames;
// The horizontal axis the truth's ankle moves most along, so one line shows the sliding.
let mx = 0, mz = 0;
for (let t = 0; t < F; t++) { mx += rec.truth[t * POSE_FLOATS + a]; mz += rec.truth[t * POSE_FLOATS + a + 2]; }
mx /= F; mz /= F;
let sxx = 0, szz = 0, sxz = 0;
for (let t = 0; t < F; t++) {
  const x = rec.truth[t * POSE_FLOATS + a] - mx, z = rec.truth[t * POSE_FLOATS + a + 2] - mz;
  sxx += x * x; szz += z * z; sxz += x * z;
}
const ang = 0.5 * Math.atan2(2 * sxz, sxx - szz), ux = Math.cos(ang), uz = Math.sin(ang);
const along = (p: ArrayLike<number>, t: number) => (p[t * POSE_FLOATS + a] - mx) * ux + (p[t * POSE_FLOATS + a + 2] - mz) * uz;
const series = [
  { name: 'ground truth', color: '#222', dash: '', get: (t: number) => along(rec.truth, t) },
  { name: 'before', color: '#d9534f', dash: '6 4', get: (t: number) => along(before.poses, t) },
  { name: 'now', color: '#2a7ae2', dash: '', get: (t: number) => along(on.poses, t) },
];
let lo = Infinity, hi = -Infinity;
for (const s of series) for (let t = 0; t < F; t++) { const v = s.get(t); lo = Math.min(lo, v); hi = Math.max(hi, v); }
const W = 760, H = 320, L = 60, R = 160, T = 36, B = 44;
const X = (t: number) => L + ((W - L - R) * t) / Math.max(1, F - 1);
const Y = (v: number) => T + ((H - T - B) * (hi - v)) / Math.max(1e-6, hi - lo);
const out: string[] = [`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="12">`,
  `<rect width="${W}" height="${H}" fill="#fff"/>`,
  `<text x="${L}" y="20" font-size="14">${escapeXml(`Left ankle, horizontal position along its main axis — ${dbName} clip ${c.name} held out, ideal input`)}</text>`];
// Shade the frames the lock held the foot.
for (let t = 0; t < F; t++) {
  if (on.footStates && on.footStates[t] & FOOT_LOCKED_L) out.push(`<rect x="${X(t).toFixed(1)}" y="${T}" width="${(X(1) - X(0) + 0.5).toFixed(2)}" height="${H - T - B}" fill="#2a7ae2" fill-opacity="0.1"/>`);
}
for (let s = 0; s <= seconds; s++) {
  const t = s * 90;
  if (t >= F) break;
  out.push(`<line x1="${X(t)}" y1="${H - B}" x2="${X(t)}" y2="${H - B + 4}" stroke="#555"/><text x="${X(t)}" y="${H - B + 16}" text-anchor="middle">${s} s</text>`);
}
const step = (hi - lo) > 0.4 ? 0.1 : 0.05;
for (let v = Math.ceil(lo / step) * step; v <= hi; v += step) {
  out.push(`<line x1="${L - 4}" y1="${Y(v).toFixed(1)}" x2="${W - R}" y2="${Y(v).toFixed(1)}" stroke="#eee"/><text x="${L - 6}" y="${(Y(v) + 4).toFixed(1)}" text-anchor="end">${(v * 100).toFixed(0)} cm</text>`);
}
series.forEach((s, i) => {
  const d = Array.from({ length: F }, (_, t) => `${t ? 'L' : 'M'}${X(t).toFixed(1)},${Y(s.get(t)).toFixed(1)}`).join('');
  out.push(`<path d="${d}" fill="none" stroke="${s.color}" stroke-width="1.6" ${s.dash ? `stroke-dasharray="${s.dash}"` : ''}/>`);
  out.push(`<line x1="${W - R + 12}" y1="${T + 14 + 18 * i}" x2="${W - R + 36}" y2="${T + 14 + 18 * i}" stroke="${s.color}" stroke-width="2" ${s.dash ? `stroke-dasharray="${s.dash}"` : ''}/><text x="${W - R + 42}" y="${T + 18 + 18 * i}">${escapeXml(s.name)}</text>`);
});
out.push(`<rect x="${W - R + 12}" y="${T + 62}" width="24" height="10" fill="#2a7ae2" fill-opacity="0.15"/><text x="${W - R + 42}" y="${T + 72}">foot locked</text>`);
// Skate while the truth's ankle is planted (the eval's definition), for the caption.
const skate = (p: Float32Array) => {
  let s = 0, n = 0;
  for (let t = 1; t < F; t++) {
    const g = Math.hypot(rec.truth[t * POSE_FLOATS + a] - rec.truth[(t - 1) * POSE_FLOATS + a], rec.truth[t * POSE_FLOATS + a + 2] - rec.truth[(t - 1) * POSE_FLOATS + a + 2]) * 90;
    if (!(g < 0.15 && rec.truth[t * POSE_FLOATS + a + 1] < 0.15)) continue;
    s += Math.hypot(p[t * POSE_FLOATS + a] - p[(t - 1) * POSE_FLOATS + a], p[t * POSE_FLOATS + a + 2] - p[(t - 1) * POSE_FLOATS + a + 2]) * 90; n++;
  }
  return (100 * s) / Math.max(1, n);
};
const caption = `left-ankle skate while the truth's is planted: before ${skate(before.poses).toFixed(1)} cm/s, now ${skate(on.poses).toFixed(1)} cm/s (lock off ${skate(off.poses).toFixed(1)})`;
out.push(`<text x="${L}" y="${H - 8}">${escapeXml(caption)}</text>`, '</svg>');
const file = join(ROOT, 'docs', 'results', 'foot-trajectory.svg');
writeFileSync(file, out.join('\n') + '\n');
console.log(`wrote ${file}: ${caption}`);
