// Compatibility path for src/engine/accentuate.ts, which imports solveTwoBone from here and passes the
// hint as a DIRECTION (elbow − shoulder). New code: import from './two-bone.ts', where solveTwoBone takes
// the hint as a POINT and solveTwoBoneDir takes a direction. Delete this file once nothing imports it.
export { solveTwoBoneDir as solveTwoBone } from './two-bone.ts';
