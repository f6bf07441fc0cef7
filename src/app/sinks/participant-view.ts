// The spectator's optional "participant's view": the camera at the participant's eyes, derived from the
// stream's head joint (the inverse of xr-input.ts's eyes → head-joint offset), looking where they look.
import * as THREE from 'three';
import { IN_HEAD_POS, IN_HEAD_QUAT } from '../../engine/types.ts';
import { EYES_TO_HEAD_JOINT } from '../xr-input.ts';
import type { StreamFrame } from '../../stream/frame.ts';
import type { FrameSink } from '../core/types.ts';
import type { Stage } from '../core/stage.ts';
import type { AvatarsSink } from './avatars.ts';

const _q = new THREE.Quaternion();
const _v = new THREE.Vector3();

export class ParticipantViewSink implements FrameSink {
  private on = false;
  private readonly saved = { position: new THREE.Vector3(), target: new THREE.Vector3() };

  constructor(private readonly stage: Stage, private readonly avatars: AvatarsSink) {}

  get enabled(): boolean { return this.on; }
  set enabled(v: boolean) {
    if (v === this.on) return;
    this.on = v;
    const { camera, orbit } = this.stage;
    this.avatars.firstPerson = v;
    if (v) { this.saved.position.copy(camera.position); this.saved.target.copy(orbit.target); orbit.enabled = false; return; }
    camera.position.copy(this.saved.position); orbit.target.copy(this.saved.target);
    camera.quaternion.identity();
    orbit.enabled = true;
    orbit.update();
  }

  consume(f: StreamFrame): void {
    if (!this.on) return;
    const inp = f.input, cam = this.stage.camera;
    _q.set(inp[IN_HEAD_QUAT], inp[IN_HEAD_QUAT + 1], inp[IN_HEAD_QUAT + 2], inp[IN_HEAD_QUAT + 3]);
    _v.set(EYES_TO_HEAD_JOINT[0], EYES_TO_HEAD_JOINT[1], EYES_TO_HEAD_JOINT[2]).applyQuaternion(_q);
    cam.position.set(inp[IN_HEAD_POS] - _v.x, inp[IN_HEAD_POS + 1] - _v.y, inp[IN_HEAD_POS + 2] - _v.z);
    cam.quaternion.copy(_q);
  }
}
