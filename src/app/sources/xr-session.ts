// Input source: the XR session. Reads this XRFrame's viewer and hand poses into the engine's input frame
// (the conversions are xr-input.ts's), draws the two controllers with their pointer rays, and hit-tests
// the rays against the panel (hover; the session's `select` event activates, see modes/play.ts).
import * as THREE from 'three';
import { HandSource, writeHand, writeHead, type PoseLike, type RateMeter } from '../xr-input.ts';
import { SIDES, type Side, type Stage } from '../core/stage.ts';
import type { FrameContext, InputSource, LiveState } from '../core/types.ts';

const _v = new THREE.Vector3();
const _q = new THREE.Quaternion();
const _minusZ = new THREE.Vector3(0, 0, -1);

export class XrSessionSource implements InputSource {
  eyeHeight = 1.6;
  private readonly handSource: Record<Side, XRInputSource | null> = { left: null, right: null };
  private readonly realPoseSeen: Record<Side, boolean> = { left: false, right: false };
  private labelFollowing = true;

  constructor(private readonly stage: Stage, private readonly state: LiveState, private readonly rate: RateMeter) {}

  /** Reads this XR frame's poses into the input frame. False if there is no XR frame or viewer pose. */
  read(ctx: FrameContext, input: Float64Array): boolean {
    const frame = ctx.xrFrame;
    if (!frame) return false;
    const ref = this.stage.renderer.xr.getReferenceSpace();
    if (!ref) return false;
    this.state.xrFrames++;
    const tMs = frame.predictedDisplayTime ?? ctx.timeMs;
    this.rate.tick(tMs);
    const viewer = frame.getViewerPose(ref);
    if (!viewer) return false;
    writeHead(input, tMs / 1000, viewer);
    this.eyeHeight = viewer.transform.position.y;
    this.followHead(viewer.transform);

    const panel = this.stage.panel;
    for (const side of SIDES) {
      const view = this.stage.controllers[side];
      let source: XRInputSource | null = null;
      const sources = frame.session.inputSources;
      for (let i = 0; i < sources.length; i++) if (sources[i].handedness === side) { source = sources[i]; break; }
      if (!source) {
        writeHand(input, side, null, HandSource.None);
        view.group.visible = false; view.hasRay = false; panel.setHover(side, null);
        continue;
      }
      // The wrist: a tracked hand's wrist joint, else the grip, else the target ray.
      const wrist = source.hand?.get('wrist');
      let pose: PoseLike | null | undefined, kind: HandSource;
      if (source.hand && wrist && frame.getJointPose) { pose = frame.getJointPose(wrist, ref) as PoseLike | undefined; kind = HandSource.Joint; }
      else if (source.gripSpace) { pose = frame.getPose(source.gripSpace, ref); kind = HandSource.Grip; }
      else { pose = frame.getPose(source.targetRaySpace, ref); kind = HandSource.TargetRay; }
      // An emulated (IMU-only) position means "lost" only for a source that has shown it can do better.
      if (this.handSource[side] !== source) { this.handSource[side] = source; this.realPoseSeen[side] = false; }
      if (pose && !pose.emulatedPosition) this.realPoseSeen[side] = true;
      writeHand(input, side, pose, kind, this.realPoseSeen[side]);
      // The pointer ray.
      const rayPose = frame.getPose(source.targetRaySpace, ref);
      if (!rayPose) { view.group.visible = false; view.hasRay = false; panel.setHover(side, null); continue; }
      view.group.matrix.fromArray(rayPose.transform.matrix);
      view.group.matrixWorldNeedsUpdate = true;
      view.group.visible = true;
      rayFromPose(rayPose, view.origin, view.dir);
      view.hasRay = true;
      const hit = panel.hit(view.origin, view.dir);
      panel.setHover(side, hit?.item.id || null);
      view.ray.scale.z = hit ? hit.distance : 0.6;
      (view.ray.material as THREE.LineBasicMaterial).opacity = hit ? 1 : 0.5;
    }
    return true;
  }

  /** The session ended: hide the controllers, forget the hand sources. */
  end(): void {
    for (const s of SIDES) { this.stage.controllers[s].group.visible = false; this.stage.panel.setHover(s, null); this.handSource[s] = null; }
    this.labelFollowing = true;
  }

  /**
   * The message label floats 1.3 m ahead of the head (heading only, a little above the eyes) and
   * follows lazily, so an error is seen wherever the user looks without being glued to the view.
   */
  private followHead(t: XRRigidTransform): void {
    const m = this.stage.messageLabel.mesh;
    if (!m.visible) return;
    const q = t.orientation;
    // heading of the head's −Z, projected on the floor
    const fx = -2 * (q.x * q.z + q.w * q.y), fz = -(1 - 2 * (q.x * q.x + q.y * q.y));
    const n = Math.hypot(fx, fz) || 1;
    _v.set(t.position.x + (fx / n) * 1.3, t.position.y + 0.28, t.position.z + (fz / n) * 1.3);
    const d = m.position.distanceTo(_v);
    if (d > 0.6) this.labelFollowing = true; else if (d < 0.03) this.labelFollowing = false;
    if (this.labelFollowing) m.position.lerp(_v, 0.08);
    m.lookAt(t.position.x, t.position.y + 0.28, t.position.z);
  }
}

/** Ray origin and unit direction (−Z) of a pose. */
export function rayFromPose(pose: XRPose, origin: THREE.Vector3, dir: THREE.Vector3): void {
  const p = pose.transform.position, q = pose.transform.orientation;
  origin.set(p.x, p.y, p.z);
  dir.copy(_minusZ).applyQuaternion(_q.set(q.x, q.y, q.z, q.w));
}
