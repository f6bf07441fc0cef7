// What the avatars sink (sinks/avatars.ts) drives: any avatar kind — the paper's skeleton, the mannequin, a
// VRM — has this surface. A body adds `group` to the scene and `mirrorGroup` under the mirror's reflecting
// parent; a skinned body puts its meshes in both and shares one skeleton between them, so the mirror copy
// costs a draw, not a second skinning update.
import type * as THREE from 'three';

export type BodyKind = 'skeleton' | 'body' | 'vrm';
export const BODY_KINDS: readonly BodyKind[] = ['skeleton', 'body', 'vrm'];
export const BODY_LABELS: Record<BodyKind, string> = { skeleton: 'Skeleton', body: 'Body', vrm: 'VRM' };

export interface AvatarBody {
  readonly group: THREE.Object3D;
  readonly mirrorGroup: THREE.Object3D;
  visible: boolean;
  /** Added to every joint when drawing (the IK avatar stands beside the CoolMoves one). */
  readonly offset: THREE.Vector3;
  showLegs: boolean;
  /** Hide what would sit around the wearer's eyes in the direct view (the mirror copy keeps it). */
  firstPerson: boolean;
  /** The pose last drawn (world joint positions, before the offset). */
  readonly shown: Float32Array;
  /**
   * Draws a pose (POSE_FLOATS world joint positions). input: the engine input frame of the same frame (head
   * and controller orientations turn the head and the hands), or null. False (nothing new drawn) when the
   * pose is not finite.
   */
  update(pose: Float32Array, input: Float64Array | null): boolean;
  dispose(): void;
}
