// Diagnostic, not in the engine (docs/evaluation.md, "Boxing cross-subject"): how the two boxers' styles differ,
// and what CoolMoves and the fair IK show for each held-out boxer on the tuning side.
//   npm run build:node && node eval/experiments/boxing-styles.mjs
// Part 1, from the database's captured rows, per trial and half (first half = tune side): medians of the stance
// width (feet, horizontal), the lead foot's lead (left foot ahead of the right, in the head-yaw frame; > 0 is
// orthodox), the wrists' and elbows' height below the head (guard), the hips' drop below and offset behind the
// head, and the head's horizontal speed (footwork). Part 2, cross-subject on the tuning side (device input, the
// engine's defaults): the shown pose's stance width and head-to-hips drop, the IK's, and the match weight share of
// mirrored windows (southpaw copies of these two orthodox boxers).
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
const B = new URL('../../.build/', import.meta.url).pathname;
const { readMotionDatabase } = await import(B + 'src/engine/motiondb.js');
const { yawOfQuat } = await import(B + 'src/engine/features.js');
const { J } = await import(B + 'src/engine/skeleton.js');
const acc = await import(B + 'src/engine/accentuate.js');
const { runEvaluation } = await import(B + 'eval/runner.js');
const { loadDatabases, extrasLoader, ROOT } = await import(B + 'eval/cli.js');

const median = (a) => { const s = Float64Array.from(a).sort(); return s[s.length >> 1]; };
const db = readMotionDatabase(new Uint8Array(readFileSync(join(ROOT, 'public', 'motiondb', 'boxing.cmdb'))));
console.log('subjects', db.meta.subjects.map((s) => `${s.id} ${s.height} m`).join(', '));
const P = db.poses, H = db.head;
for (const c of db.meta.clips) {
  const half = Math.floor(c.frames / 2);
  for (const [lo, hi, side] of [[0, half, 'tune'], [half, c.frames, 'untuned']]) {
    const S = { stance: [], lead: [], wristDrop: [], elbowDrop: [], hipsDrop: [], hipsBehind: [], headSpeed: [] };
    for (let f = lo; f < hi; f++) {
      const r = c.poseOffset + f, o = r * 63, h = r * 7;
      const yaw = yawOfQuat(H[h + 3], H[h + 4], H[h + 5], H[h + 6]), cy = Math.cos(yaw), sy = Math.sin(yaw);
      // Head-relative joint in the head-yaw frame (forward −Z).
      const loc = (j) => [cy * P[o + 3 * j] - sy * P[o + 3 * j + 2], P[o + 3 * j + 1], sy * P[o + 3 * j] + cy * P[o + 3 * j + 2]];
      const lf = loc(J.leftFoot), rf = loc(J.rightFoot), hips = loc(J.hips);
      S.stance.push(Math.hypot(lf[0] - rf[0], lf[2] - rf[2]));
      S.lead.push(rf[2] - lf[2]);
      S.wristDrop.push(-(loc(J.leftHand)[1] + loc(J.rightHand)[1]) / 2);
      S.elbowDrop.push(-(loc(J.leftLowerArm)[1] + loc(J.rightLowerArm)[1]) / 2);
      S.hipsDrop.push(-hips[1]); S.hipsBehind.push(hips[2]);
      if (f > lo) S.headSpeed.push(Math.hypot(H[h] - H[h - 7], H[h + 2] - H[h - 5]) * db.meta.sampleRate);
    }
    console.log(`${c.name} ${side.padEnd(7)} ` + Object.entries(S).map(([k, v]) => `${k} ${median(v).toFixed(3)}`).join('  '));
  }
}

const proto = acc.Accentuator.prototype, solve = proto.solve;
let st = { shown: [], drop: [], ik: [], ikDrop: [], mirrored: 0, n: 0 };
const lf = 3 * J.leftFoot, rf = 3 * J.rightFoot, hp = 3 * J.hips, hd = 3 * J.head;
proto.solve = function (input, out) {
  const r = solve.call(this, input, out);
  const k = this.ikPose;
  st.shown.push(Math.hypot(out[lf] - out[rf], out[lf + 2] - out[rf + 2])); st.drop.push(out[hd + 1] - out[hp + 1]);
  st.ik.push(Math.hypot(k[lf] - k[rf], k[lf + 2] - k[rf + 2])); st.ikDrop.push(k[hd + 1] - k[hp + 1]);
  const n0 = this.matches[0], n1 = this.matches[1];
  let mir = 0, tot = 0;
  for (let h = 0; h < 2; h++) {
    const share = this.matches[h] > 0 ? (n0 > 0 && n1 > 0 ? 0.5 : 1) : 0;
    for (let m = 0; m < this.matches[h]; m++) { const w = share * this.weights[h][m]; tot += w; if (this.db.windowRow[this.rows[h][m]] >= this.db.frames) mir += w; }
  }
  if (tot > 0) { st.mirrored += mir / tot; st.n++; }
  return r;
};
runEvaluation({ databases: loadDatabases({ dbs: ['boxing'], motiondb: join(ROOT, 'public', 'motiondb') }), conditions: ['coolmoves'], protocols: ['crossSubject'], split: 'tune', extras: extrasLoader(), log: (s) => {
  if (!/subject/.test(s)) return;
  console.log(`held out ${s.match(/subject (\S+)/)[1]}: shown stance ${median(st.shown).toFixed(3)} head-hips ${median(st.drop).toFixed(3)} | IK stance ${median(st.ik).toFixed(3)} head-hips ${median(st.ikDrop).toFixed(3)} | mirrored match weight ${(st.mirrored / st.n).toFixed(3)}`);
  st = { shown: [], drop: [], ik: [], ikDrop: [], mirrored: 0, n: 0 };
} });
