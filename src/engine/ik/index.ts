// The IK baseline's public surface: the solver, the skeleton's proportions and calibration helpers, and
// the general pieces (two-bone solver, vector/quaternion math) other engine modules may reuse.
export { IkSolver, IkState, DEFAULT_IK, MAX_JOINT_DISTANCE, type IkOptions } from './solver.ts';
export {
  PROPORTIONS, UPPER_ARM, FOREARM, HAND_TIP, DEFAULT_SPAN_RATIO, MIN_HEIGHT, MAX_HEIGHT, MIN_SPAN_RATIO,
  MAX_SPAN_RATIO, resolveBody, restPose, restOffsets, boneLengthsForBody, standingHeadHeight, handTipLength,
  type ResolvedBody,
} from './proportions.ts';
export { heightFromHeadY, armSpanFromWrists, wristsFromArmSpan, StandingHeightEstimator, STILL_TAU, TPoseSpanDetector } from './calibration.ts';
export { solveTwoBone, solveTwoBoneDir } from './two-bone.ts';
export { Locomotion, DEFAULT_LOCOMOTION, type LocomotionOptions } from './locomotion.ts';
export { Torso, DEFAULT_TORSO, type TorsoOptions } from './torso.ts';
export { BodyYaw, DEFAULT_BODY_YAW, handsHeading, type BodyYawOptions } from './body-yaw.ts';
export { elbowHint, clavicleRotation, relaxedHand, DEFAULT_ARM, type ArmOptions } from './arms.ts';
export * from './math.ts';
