// The avatars sink: the two skeletal avatars (CoolMoves blue, IK white), each drawn directly and as its
// mirror copy, from a StreamFrame. Every mode that shows avatars uses this one sink, so the layout rule
// ("both": IK 0.9 m to the user's left) and the first-person rule live here once.
//
// Adding an avatar kind (e.g. a VRM body driven by the same pose): give it the SkeletalAvatar surface
// the sink uses (`group` and `mirrorGroup` to add to the scene, `visible`, `offset`, `showLegs`,
// `firstPerson`, `update(pose)`), and put it in `bodies` below (or swap it for a skeleton); the sink
// drives every body the same way.
import * as THREE from 'three';
import { AVATAR_COLORS, SkeletalAvatar } from '../avatar.ts';
import { FrameFlag, type StreamFrame } from '../../stream/frame.ts';
import type { FrameSink, LiveState } from '../core/types.ts';
import type { Stage } from '../core/stage.ts';

/** Where the IK avatar stands when both are shown: beside the CoolMoves one (the user's left). */
export const IK_SIDE_OFFSET = new THREE.Vector3(-0.9, 0, 0);
const _zero = new THREE.Vector3();

export class AvatarsSink implements FrameSink {
  readonly cm = new SkeletalAvatar({ name: 'CoolMoves', color: AVATAR_COLORS.coolmoves });
  readonly ik = new SkeletalAvatar({ name: 'IK', color: AVATAR_COLORS.ik });
  /** In the headset: the wearer's own head is hidden from the direct view. */
  firstPerson = false;
  /**
   * The study's third-person layout (modes/study.ts): both avatars stand where these offsets put them,
   * neither in first person. null: the usual layout.
   */
  studyLayout: { cm: THREE.Vector3; ik: THREE.Vector3 } | null = null;
  constructor(stage: Stage, private readonly state: LiveState) {
    for (const a of [this.cm, this.ik]) { stage.scene.add(a.group); stage.mirror.reflected.add(a.mirrorGroup); }
    this.cm.visible = false;
  }

  get cmVisible(): boolean { return this.cm.visible; }
  get ikVisible(): boolean { return this.ik.visible; }

  /** The hands the user punches with: the shown CoolMoves pose, else the IK pose. */
  get hands(): Float32Array { return this.cm.visible ? this.cm.shown : this.ik.shown; }

  consume(f: StreamFrame): void {
    const cmShown = (f.flags & FrameFlag.CoolMovesShown) !== 0, ikShown = (f.flags & FrameFlag.IkShown) !== 0;
    const legs = (f.flags & FrameFlag.Legs) !== 0;
    const both = cmShown && ikShown;
    this.cm.showLegs = legs; this.ik.showLegs = legs;
    const study = this.studyLayout;
    this.ik.offset.copy(study ? study.ik : both ? IK_SIDE_OFFSET : _zero);
    this.cm.offset.copy(study ? study.cm : _zero);
    this.ik.firstPerson = this.firstPerson && !both && !study;
    this.cm.firstPerson = this.firstPerson && !study;
    if (ikShown && !this.ik.update(f.ik)) this.state.nonFinitePoses++;
    if (cmShown && !this.cm.update(f.coolmoves)) this.state.nonFinitePoses++;
    this.cm.visible = cmShown;
    this.ik.visible = ikShown;
  }
}
