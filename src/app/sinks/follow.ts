// Spectator sinks: the orbit camera's target follows the avatar's hips, and the two controllers are
// drawn at the frame's wrists (the stream carries the wrist poses the engine saw, not the pointer rays).
import * as THREE from 'three';
import { J } from '../../engine/skeleton.ts';
import { IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_QUAT, IN_RIGHT_TRACKED } from '../../engine/types.ts';
import { FrameFlag, type StreamFrame } from '../../stream/frame.ts';
import type { FrameSink } from '../core/types.ts';
import type { Stage } from '../core/stage.ts';

const _v = new THREE.Vector3();
const _q = new THREE.Quaternion();
const _one = new THREE.Vector3(1, 1, 1);

/** Eases the orbit camera's target towards the shown avatar's hips. */
export class FollowCameraSink implements FrameSink {
  constructor(private readonly stage: Stage) {}
  consume(f: StreamFrame): void {
    const src = f.flags & FrameFlag.CoolMovesShown ? f.coolmoves : f.ik;
    _v.set(src[3 * J.hips], src[3 * J.hips + 1] + 0.1, src[3 * J.hips + 2]);
    this.stage.orbit.target.lerp(_v, 0.05);
  }
}

/** Draws a controller model at each tracked wrist of the frame. */
export class ControllersSink implements FrameSink {
  constructor(private readonly stage: Stage) {}
  consume(f: StreamFrame): void {
    const inp = f.input;
    for (const [side, pos, quat, tracked] of SIDES) {
      const view = this.stage.controllers[side];
      view.group.visible = inp[tracked] !== 0;
      if (!view.group.visible) continue;
      view.ray.visible = false;
      view.group.matrix.compose(_v.set(inp[pos], inp[pos + 1], inp[pos + 2]), _q.set(inp[quat], inp[quat + 1], inp[quat + 2], inp[quat + 3]), _one);
      view.group.matrixWorldNeedsUpdate = true;
    }
  }
}

const SIDES = [['left', IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED], ['right', IN_RIGHT_POS, IN_RIGHT_QUAT, IN_RIGHT_TRACKED]] as const;
