// `npm run bench:browser`, the page's own per-frame costs for the budget table (docs/performance.md):
//   render:   the app's two skeletal avatars (src/app/avatar.ts, with their mirror copies) updated from a
//             replayed pose and drawn twice (one view per eye) by three.js into a 640 × 360 canvas; the CPU
//             time of update + renderer.render on this thread. Headless Chromium draws with SwiftShader (a
//             CPU GL), so this is the CPU side of drawing, not a headset's GPU time.
//   skinning: what a skinned avatar adds per frame on the CPU: the rig fit (src/engine/rig/fit.ts: pose →
//             the rig's bone rotations) and three.js's bone matrices for a 55-bone skeleton (VRM humanoid
//             size; the vertex skinning itself runs on the GPU).
import * as THREE from 'three';
import { SkeletalAvatar } from '../../src/app/avatar.ts';
import { RigFit } from '../../src/engine/rig/fit.ts';
import { ROTATION_FLOATS } from '../../src/engine/rig/rotations.ts';
import { JOINT_COUNT, POSE_FLOATS } from '../../src/engine/skeleton.ts';
import { readMotionDatabase } from '../../src/engine/motiondb.ts';
import { rowInputFrame, rowWorldPose } from '../../src/engine/replay.ts';
import { INPUT_FLOATS } from '../../src/engine/types.ts';
import { stats } from '../workload.ts';

const nextFrame = () => new Promise<number>((r) => requestAnimationFrame(r));

export async function frameCosts(url: string, frames: number) {
  const db = readMotionDatabase(await (await fetch(url)).arrayBuffer());
  const canvas = document.createElement('canvas');
  canvas.width = 640; canvas.height = 360;
  document.body.append(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
  renderer.setSize(640, 360, false);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.5));
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(8, 8), new THREE.MeshLambertMaterial({ color: 0x808080 }));
  floor.rotation.x = -Math.PI / 2;
  scene.add(floor);
  const mirror = new THREE.Group();
  mirror.scale.z = -1; mirror.position.z = -3;
  scene.add(mirror);
  const avatars = [new SkeletalAvatar({ name: 'coolmoves', color: 0x2f74ff }), new SkeletalAvatar({ name: 'ik', color: 0xf4f4f4 })];
  for (const a of avatars) { scene.add(a.group); mirror.add(a.mirrorGroup); }
  avatars[1].offset.set(0.8, 0, 0);
  const eyes = [-0.032, 0.032].map((x) => { const c = new THREE.PerspectiveCamera(90, 640 / 360, 0.05, 50); c.position.set(x, 1.6, 2.5); c.lookAt(0, 1, 0); return c; });

  // The rig: the database's first frame stands in for a rig's rest pose (only the cost is measured here).
  const rest = new Float32Array(POSE_FLOATS);
  rowWorldPose(db, 0, rest);
  const fit = new RigFit(rest);
  const rotations = new Float64Array(ROTATION_FLOATS);
  const bones: THREE.Bone[] = [];
  for (let i = 0; i < 55; i++) { const b = new THREE.Bone(); b.position.set(0, 0.05, 0); if (i > 0) bones[i - 1 - (i % 3 === 0 ? 1 : 0)].add(b); bones.push(b); }
  const skeleton = new THREE.Skeleton(bones);
  const rigRoot = bones[0];

  const pose = new Float32Array(POSE_FLOATS), input = new Float64Array(INPUT_FLOATS);
  const render: number[] = [], update: number[] = [], skin: number[] = [];
  for (let f = 0; f < frames + 60; f++) {
    await nextFrame();
    const row = f % db.frames;
    rowWorldPose(db, row, pose);
    rowInputFrame(db, row, f / 90, input);
    let t = performance.now();
    for (const a of avatars) a.update(pose);
    const t1 = performance.now();
    for (const e of eyes) renderer.render(scene, e);
    const t2 = performance.now();
    fit.solve(pose, input, rotations);
    for (let i = 0; i < bones.length; i++) {
      const j = (i % JOINT_COUNT) * 4;
      bones[i].quaternion.set(rotations[j], rotations[j + 1], rotations[j + 2], rotations[j + 3]);
    }
    rigRoot.updateMatrixWorld(true);
    skeleton.update();
    const t3 = performance.now();
    if (f >= 60) { update.push(t1 - t); render.push(t2 - t1); skin.push(t3 - t2); }
    t = t3;
  }
  renderer.dispose();
  canvas.remove();
  return { avatarUpdate: stats(update), render: stats(render), skinning: stats(skin), frames };
}
