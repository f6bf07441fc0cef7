// The avatars sink: the two avatars (CoolMoves blue, IK white), each drawn directly and as its mirror copy,
// from a StreamFrame. Every mode that shows avatars uses this one sink, so the layout rule ("both": IK 0.9 m
// to the user's left), the first-person rule and the body kind live here once.
//
// Body kinds (the panel's "Skeleton / Body / VRM"): the paper's skeleton (avatar.ts), the skinned mannequin
// (bodies/mannequin.ts, the default) or a VRM (bodies/vrm-body.ts, one instance per avatar). All have the
// AvatarBody surface (bodies/body.ts); the sink drives whichever is chosen and hides the others. The
// skeletons stay the record of what is shown (`shown`, `offset`, `rejectedPoses`) whatever the kind, so
// the tests, the relay and the room read one place.
import * as THREE from 'three';
import { AVATAR_COLORS, SkeletalAvatar } from '../avatar.ts';
import { Mannequin } from '../bodies/mannequin.ts';
import type { AvatarBody, BodyKind } from '../bodies/body.ts';
import type { VrmBody } from '../bodies/vrm-body.ts';
import { FrameFlag, type StreamFrame } from '../../stream/frame.ts';
import { IN_LEFT_TRACKED, IN_RIGHT_TRACKED, INPUT_FLOATS } from '../../engine/types.ts';
import type { FrameSink, LiveState } from '../core/types.ts';
import type { Stage } from '../core/stage.ts';

/** Where the IK avatar stands when both are shown: beside the CoolMoves one (the user's left). */
export const IK_SIDE_OFFSET = new THREE.Vector3(-0.9, 0, 0);
const _zero = new THREE.Vector3();

/** Per-frame CPU cost of the bodies (rotations, bone transforms, VRM update with spring bones), ms, smoothed. */
export interface BodyTiming { kind: BodyKind; updateMs: number; frames: number }

export class AvatarsSink implements FrameSink {
  readonly cm = new SkeletalAvatar({ name: 'CoolMoves', color: AVATAR_COLORS.coolmoves });
  readonly ik = new SkeletalAvatar({ name: 'IK', color: AVATAR_COLORS.ik });
  /** The mannequins share the skeletons' materials, so a colour change (the study's neutral look) applies to both. */
  readonly cmBody: Mannequin;
  readonly ikBody: Mannequin;
  cmVrm: VrmBody | null = null;
  ikVrm: VrmBody | null = null;
  /** What is drawn: 'body' (the mannequin) by default; 'vrm' falls back to the mannequin until a VRM is loaded. */
  kind: BodyKind = 'body';
  /** In the headset: the wearer's own head is hidden from the direct view. */
  firstPerson = false;
  /**
   * The study's third-person layout (modes/study.ts): both avatars stand where these offsets put them,
   * neither in first person. null: the usual layout.
   */
  studyLayout: { cm: THREE.Vector3; ik: THREE.Vector3 } | null = null;
  readonly timing: BodyTiming = { kind: 'body', updateMs: 0, frames: 0 };
  private readonly replayInput = new Float64Array(INPUT_FLOATS);

  constructor(private readonly stage: Stage, private readonly state: LiveState) {
    this.cmBody = new Mannequin({ name: 'CoolMoves', material: this.cm.material });
    this.ikBody = new Mannequin({ name: 'IK', material: this.ik.material });
    for (const a of [this.cm, this.ik, this.cmBody, this.ikBody]) this.add(a);
    for (const a of [this.cm, this.ik, this.cmBody, this.ikBody]) a.visible = false;
  }

  private add(a: AvatarBody | SkeletalAvatar): void {
    this.stage.scene.add(a.group);
    this.stage.mirror.reflected.add(a.mirrorGroup);
  }

  /** The kind actually drawn ('vrm' without a loaded VRM draws the mannequin). */
  get drawnKind(): BodyKind { return this.kind === 'vrm' && !this.cmVrm ? 'body' : this.kind; }

  private bodyFor(role: 'cm' | 'ik'): AvatarBody | SkeletalAvatar {
    const k = this.drawnKind;
    if (k === 'skeleton') return role === 'cm' ? this.cm : this.ik;
    if (k === 'vrm') return (role === 'cm' ? this.cmVrm : this.ikVrm)!;
    return role === 'cm' ? this.cmBody : this.ikBody;
  }

  /** Replaces the VRM pair (the old one is removed and disposed). */
  setVrm(cm: VrmBody | null, ik: VrmBody | null): void {
    for (const old of [this.cmVrm, this.ikVrm]) {
      if (!old) continue;
      old.group.removeFromParent(); old.mirrorGroup.removeFromParent(); old.dispose();
    }
    this.cmVrm = cm; this.ikVrm = ik;
    for (const v of [cm, ik]) if (v) { this.add(v); v.visible = false; }
  }

  /** The calibrated height: the mannequins are rebuilt for it and the VRMs rescaled. */
  setHeight(height: number): void {
    this.cmBody.setHeight(height); this.ikBody.setHeight(height);
    this.cmVrm?.setHeight(height); this.ikVrm?.setHeight(height);
  }

  get cmVisible(): boolean { return this.bodyFor('cm').visible; }
  get ikVisible(): boolean { return this.bodyFor('ik').visible; }

  /** The hands the user punches with: the shown CoolMoves pose, else the IK pose. */
  get hands(): Float32Array { return this.cmVisible ? this.cm.shown : this.ik.shown; }

  consume(f: StreamFrame): void {
    const cmShown = (f.flags & FrameFlag.CoolMovesShown) !== 0, ikShown = (f.flags & FrameFlag.IkShown) !== 0;
    const legs = (f.flags & FrameFlag.Legs) !== 0;
    const both = cmShown && ikShown;
    const study = this.studyLayout;
    const cmA = this.bodyFor('cm'), ikA = this.bodyFor('ik');
    // The skeletons record the layout whatever is drawn.
    this.ik.offset.copy(study ? study.ik : both ? IK_SIDE_OFFSET : _zero);
    this.cm.offset.copy(study ? study.cm : _zero);
    ikA.offset.copy(this.ik.offset); cmA.offset.copy(this.cm.offset);
    cmA.showLegs = legs; ikA.showLegs = legs;
    ikA.firstPerson = this.firstPerson && !both && !study;
    cmA.firstPerson = this.firstPerson && !study;
    // A skinned body turns the hands with the controllers only in a headset: a replay's input frame holds
    // no wrist orientations (the hands then follow the forearms). The head's orientation is real in both.
    let input = f.input;
    if ((f.flags & FrameFlag.Headset) === 0) {
      input = this.replayInput; input.set(f.input);
      input[IN_LEFT_TRACKED] = 0; input[IN_RIGHT_TRACKED] = 0;
    }
    const t0 = performance.now();
    if (ikShown) this.draw(ikA, this.ik, f.ik, input);
    if (cmShown) this.draw(cmA, this.cm, f.coolmoves, input);
    const dt = performance.now() - t0;
    if (this.timing.kind !== this.drawnKind) { this.timing.kind = this.drawnKind; this.timing.updateMs = dt; this.timing.frames = 0; }
    this.timing.updateMs += (dt - this.timing.updateMs) * 0.05;
    this.timing.frames++;
    for (const a of [this.cm, this.ik, this.cmBody, this.ikBody, this.cmVrm, this.ikVrm]) {
      if (a) a.visible = (a === cmA && cmShown) || (a === ikA && ikShown);
    }
  }

  private draw(a: AvatarBody | SkeletalAvatar, skel: SkeletalAvatar, pose: Float32Array, input: Float64Array): void {
    if (a === skel) { if (!skel.update(pose)) this.state.nonFinitePoses++; return; }
    if ((a as AvatarBody).update(pose, input)) skel.shown.set(pose);
    else { skel.rejectedPoses++; this.state.nonFinitePoses++; }
  }
}
