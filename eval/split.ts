// The tuning split: parameters are chosen on the "tune" half of the held-out frames and reported on all.
// A held-out clip belongs to "tune" when its trial number (the digits after the last "_") is odd, and to
// "holdout" when it is even; the one-trial halves split sends its first half to "tune", its second to
// "holdout". The searched database is whatever the fold's protocol leaves in: the split only chooses
// which held-out frames a tuning run replays.
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import type { Fold, Segment } from './folds.ts';

export type SplitName = 'tune' | 'holdout' | 'all';

export function trialNumber(trial: string): number {
  const m = /(\d+)\D*$/.exec(trial);
  return m ? Number(m[1]) : NaN;
}

export function splitOf(db: MotionDatabase, fold: Fold, seg: Segment): 'tune' | 'holdout' {
  if (fold.split === 'halves') return fold.name.endsWith('first half') ? 'tune' : 'holdout';
  return trialNumber(db.meta.clips[seg.clip].trial) % 2 === 1 ? 'tune' : 'holdout';
}

export function segmentFilterFor(split: SplitName): ((db: { db: MotionDatabase }, fold: Fold, seg: Segment) => boolean) | undefined {
  if (split === 'all') return undefined;
  return (d, fold, seg) => splitOf(d.db, fold, seg) === split;
}
