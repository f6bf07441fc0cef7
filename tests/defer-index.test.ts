// Deferred index build (AccentuatorOptions.deferIndex, used by the Worker so the first pose does not wait
// for the search trees): the engine answers through the exact brute-force scan until upgradeIndex() has
// built each hand's tree, and every pose — before, between and after the two upgrades — is bit-identical
// to an engine that built its trees up front. The control shows the comparison can see a difference: an
// approximate backend does change poses.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine, type EngineSession } from '../src/engine/session.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import { applyWorkload, workload } from '../bench/workload.ts';

const DB = join(import.meta.dirname, '..', 'public', 'motiondb', 'walk-sad.cmdb');

function run(db: ReturnType<typeof readMotionDatabase>, e: EngineSession, frames: number, onFrame?: (f: number) => void): Float32Array[] {
  const w = workload(db);
  applyWorkload(e, w);
  const input = new Float64Array(INPUT_FLOATS), out: Float32Array[] = [];
  for (let f = 0; f < frames; f++) {
    onFrame?.(f);
    w.frame(f, input);
    const pose = new Float32Array(POSE_FLOATS);
    e.solve(input, pose);
    out.push(pose);
  }
  return out;
}

describe.skipIf(!existsSync(DB))('deferred index build', () => {
  const db = readMotionDatabase(readFileSync(DB));

  it('answers through brute force until upgraded, one hand per call, with the same poses throughout', () => {
    const want = run(db, createEngine(db), 120);
    const deferred = createEngine(db, { deferIndex: true });
    expect(deferred.indexPending).toBe(true);
    expect(deferred.backend).toBe('flat-kdtree'); // what it will search, not the stand-in
    const pending: boolean[] = [];
    const got = run(db, deferred, 120, (f) => { if (f === 40 || f === 80) pending.push(deferred.upgradeIndex()); });
    expect(pending).toEqual([true, false]);
    expect(deferred.indexPending).toBe(false);
    expect(deferred.upgradeIndex()).toBe(false);
    for (let f = 0; f < want.length; f++) expect(Array.from(got[f]), `frame ${f}`).toEqual(Array.from(want[f]));
    // A rebuild (another held-out range) defers again.
    deferred.excludeClip(null);
    expect(deferred.indexPending).toBe(true);
  });

  it('control: an approximate backend in the same comparison gives different poses', () => {
    const want = run(db, createEngine(db), 120);
    const approx = run(db, createEngine(db, { backend: 'pca-scan', params: { kLeft: 20, kRight: 20 } }), 120);
    expect(approx.some((p, f) => p.some((v, i) => v !== want[f][i]))).toBe(true);
  });

  it('only the default backend is deferred; another is built at once', () => {
    expect(createEngine(db, { deferIndex: true, backend: 'pca-scan' }).indexPending).toBe(false);
  });
});
