// Do left–right mirrored windows help boxing now that it has two boxers (issue 17)? The engine derives them
// at load where META.mirrorWindows (boxing's is false, ingest/activities.json); this turns them on in memory
// and compares, cross-subject, on the tuning split. Run after `npm run build:node`:
//   node eval/experiments/boxing-mirror.mjs
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';
const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const { readMotionDatabase } = await import(join(root, '.build/src/engine/motiondb.js'));
const { withMirroredWindows } = await import(join(root, '.build/src/engine/mirror.js'));
const { runEvaluation } = await import(join(root, '.build/eval/runner.js'));
const { extrasLoader } = await import(join(root, '.build/eval/cli.js'));
const file = join(root, 'public/motiondb/boxing.cmdb');
const stored = readMotionDatabase(new Uint8Array(readFileSync(file)), { stored: true });
const mirrored = withMirroredWindows({ ...stored, meta: { ...stored.meta, mirrorWindows: true } });
const load = extrasLoader();
for (const [name, db] of [['stored', stored], ['mirrored', mirrored]]) {
  const d = { name: 'boxing', activity: 'boxing', db, file };
  const r = runEvaluation({ databases: [d], conditions: ['coolmoves', 'ik'], protocols: ['crossSubject'], split: 'tune', extras: () => load(d) });
  const m = r.conditions.coolmoves.crossSubject, k = r.conditions.ik.crossSubject;
  console.log(`${name}: ${db.windows} windows; tuning split, cross-subject freeCm CoolMoves ${m.freeCm.toFixed(2)}, fair IK ${k.freeCm.toFixed(2)} (${m.frames} frames)`);
}
