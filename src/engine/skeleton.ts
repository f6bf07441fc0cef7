// The canonical 21-joint skeleton every database, solver and renderer shares.
// Names are the VRM humanoid bone names, so a VRM avatar can be driven later without a mapping table.
// Order matters: it is the row order of every pose array (joint j occupies floats 3j..3j+2), and every
// joint's parent comes before it, so a single forward pass over the array visits parents first.

export const JOINT_NAMES = [
  'hips', 'spine', 'chest', 'neck', 'head',
  'leftShoulder', 'leftUpperArm', 'leftLowerArm', 'leftHand',
  'rightShoulder', 'rightUpperArm', 'rightLowerArm', 'rightHand',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'leftToes',
  'rightUpperLeg', 'rightLowerLeg', 'rightFoot', 'rightToes',
] as const;

export type JointName = (typeof JOINT_NAMES)[number];

export const JOINT_COUNT = 21;
/** Floats in one pose: x, y, z per joint, metres, Y up, the avatar facing −Z at rest. */
export const POSE_FLOATS = JOINT_COUNT * 3;

/** Parent index per joint (−1 for the root). */
export const PARENTS: Int8Array = Int8Array.from([
  -1, 0, 1, 2, 3,
  2, 5, 6, 7,
  2, 9, 10, 11,
  0, 13, 14, 15,
  0, 17, 18, 19,
]);

export const J = Object.fromEntries(JOINT_NAMES.map((n, i) => [n, i])) as Record<JointName, number>;

/** The joints each hand's matches drive (paper 3.1.4: "the hand, elbow, and shoulder"). */
export const LEFT_ARM: readonly number[] = [J.leftShoulder, J.leftUpperArm, J.leftLowerArm, J.leftHand];
export const RIGHT_ARM: readonly number[] = [J.rightShoulder, J.rightUpperArm, J.rightLowerArm, J.rightHand];

/** Evaluation groups as the paper's Figure 4 names them. */
export const UPPER_BODY: readonly number[] = [
  J.spine, J.chest, J.neck, J.head, ...LEFT_ARM, ...RIGHT_ARM,
];
export const LOWER_BODY: readonly number[] = [
  J.hips,
  J.leftUpperLeg, J.leftLowerLeg, J.leftFoot, J.leftToes,
  J.rightUpperLeg, J.rightLowerLeg, J.rightFoot, J.rightToes,
];
