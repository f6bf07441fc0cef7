// A pose on a rig with other proportions (a VRM avatar): the rotation solver gives bone rotations, but a rig
// whose arms are shorter or whose shoulders sit elsewhere than the pose's would put its wrists beside the
// controllers. RigFit poses the rig's own skeleton with the pose's rotations (forward kinematics from the
// pose's hips), re-solves each arm shoulder → elbow → wrist onto the pose's wrist with the rig's bone
// lengths (two-bone IK, bending towards the pose's elbow), and re-solves the arms' rotations on that
// fitted pose (the rest of the rig keeps the first rotations). So the rig's wrists reach the pose's wrists
// wherever its arms can; everything else keeps the pose's bone directions. Pure, allocation-free per frame.
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../skeleton.ts';
import { solveTwoBone } from '../ik/two-bone.ts';
import { ROTATION_FLOATS, RotationSolver, forwardKinematics } from './rotations.ts';

type Arr = Float32Array | Float64Array;

const ARMS = [
  [J.leftUpperArm, J.leftLowerArm, J.leftHand],
  [J.rightUpperArm, J.rightLowerArm, J.rightHand],
] as const;

export class RigFit {
  /** The fitted pose of the last solve (the rig's joints in the world). */
  readonly fitted = new Float64Array(POSE_FLOATS);
  /** Each wrist's distance to the pose's wrist after the fit (0 when the rig's arm reaches), metres. */
  readonly wristMiss = new Float64Array(2);
  private readonly solver: RotationSolver;
  private readonly offsets = new Float64Array(POSE_FLOATS);
  private readonly scratch = new Float64Array(ROTATION_FLOATS);
  private readonly len = new Float64Array(JOINT_COUNT);

  /** rest: the rig's rest joint positions (POSE_FLOATS, T-pose facing −Z), in metres at the size it is drawn. */
  constructor(rest: ArrayLike<number>) {
    this.solver = new RotationSolver(rest);
    for (let j = 1; j < JOINT_COUNT; j++) {
      const p = PARENTS[j];
      const dx = rest[3 * j] - rest[3 * p], dy = rest[3 * j + 1] - rest[3 * p + 1], dz = rest[3 * j + 2] - rest[3 * p + 2];
      this.offsets[3 * j] = dx; this.offsets[3 * j + 1] = dy; this.offsets[3 * j + 2] = dz;
      this.len[j] = Math.sqrt(dx * dx + dy * dy + dz * dz);
    }
  }

  reset(): void { this.solver.reset(); }

  /** Global bone rotations of the last solve (the fitted pose's), ROTATION_FLOATS. */
  get global(): Float64Array { return this.solver.global; }

  /** The rig's bone length from its parent per joint, metres. */
  boneLength(j: number): number { return this.len[j]; }

  /**
   * pose: POSE_FLOATS world joints; input: the engine input frame (orientations) or null. out: ROTATION_FLOATS
   * local rotations for the rig (the root's is global; the rig's hips go to the pose's hips). False if the
   * pose is not finite (out untouched).
   */
  solve(pose: Arr, input: Float64Array | null, out: Arr): boolean {
    if (!this.solver.solve(pose, input, out)) return false;
    const f = this.fitted, off = this.offsets;
    off[0] = pose[0]; off[1] = pose[1]; off[2] = pose[2];
    forwardKinematics(out, off, f, this.scratch);
    for (let side = 0; side < 2; side++) {
      const [ua, la, ha] = ARMS[side];
      this.wristMiss[side] = solveTwoBone(f, ua, la, ha,
        pose[3 * ha], pose[3 * ha + 1], pose[3 * ha + 2],
        // Bend towards the pose's elbow, carried to the rig's shoulder.
        f[3 * ua] + pose[3 * la] - pose[3 * ua], f[3 * ua + 1] + pose[3 * la + 1] - pose[3 * ua + 1], f[3 * ua + 2] + pose[3 * la + 2] - pose[3 * ua + 2],
        this.len[la], this.len[ha]);
    }
    return this.solver.resolveArms(f, input, out);
  }
}
