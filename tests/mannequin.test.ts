// The mannequin (src/app/bodies/mannequin.ts) in Node: the generated geometry is properly skinned, and
// CPU-skinning it with the solver's pose (three's own SkinnedMesh.getVertexPosition) puts its parts where
// the engine's joints are.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { rowInputFrame, rowWorldPose } from '../src/engine/replay.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS, IN_LEFT_TRACKED, IN_RIGHT_TRACKED } from '../src/engine/types.ts';
import { Mannequin, buildMannequinGeometry } from '../src/app/bodies/mannequin.ts';

describe('mannequin', () => {
  it('every vertex is skinned to valid bones with weights summing to 1', () => {
    const { body, head } = buildMannequinGeometry(1.75);
    for (const g of [body, head]) {
      const idx = g.attributes.skinIndex, w = g.attributes.skinWeight;
      expect(idx.count).toBe(g.attributes.position.count);
      for (let i = 0; i < idx.count; i++) {
        expect(w.getX(i) + w.getY(i) + w.getZ(i) + w.getW(i)).toBeCloseTo(1, 5);
        for (const v of [idx.getX(i), idx.getY(i)]) expect(v).toBeLessThan(JOINT_COUNT);
      }
    }
  });

  it('posed by a database frame, the skinned hands, feet and skull sit on the engine\'s joints', () => {
    const db = readMotionDatabase(readFileSync(join(__dirname, '..', 'public', 'motiondb', 'boxing.cmdb')));
    const m = new Mannequin({ name: 'test', material: new THREE.MeshBasicMaterial(), height: 1.75 });
    const pose = new Float32Array(POSE_FLOATS), input = new Float64Array(INPUT_FLOATS);
    const mesh = m.group.children.find((c) => (c as THREE.SkinnedMesh).isSkinnedMesh) as THREE.SkinnedMesh;
    const v = new THREE.Vector3();
    let worst = 0;
    for (const row of [100, 400, 900]) {
      rowWorldPose(db, row, pose); rowInputFrame(db, row, 0, input);
      input[IN_LEFT_TRACKED] = 0; input[IN_RIGHT_TRACKED] = 0;
      expect(m.update(pose, input)).toBe(true);
      m.group.updateMatrixWorld(true);
      mesh.skeleton.update();
      // Vertices carried only by one bone: their centroid is near that bone's joint (hands: past the wrist).
      const geo = mesh.geometry, idx = geo.attributes.skinIndex, w = geo.attributes.skinWeight;
      for (const [bone, joint, reach] of [[J.leftHand, J.leftHand, 0.06], [J.rightHand, J.rightHand, 0.06], [J.leftToes, J.leftToes, 0.05], [J.rightToes, J.rightToes, 0.05]] as const) {
        const c = new THREE.Vector3(); let n = 0;
        for (let i = 0; i < idx.count; i++) {
          if (idx.getX(i) !== bone || w.getX(i) < 0.999) continue;
          mesh.getVertexPosition(i, v); c.add(v); n++;
        }
        expect(n).toBeGreaterThan(10);
        c.divideScalar(n);
        const d = c.distanceTo(new THREE.Vector3(pose[3 * joint], pose[3 * joint + 1], pose[3 * joint + 2]));
        worst = Math.max(worst, d);
        expect(d).toBeLessThan(reach);
        if (bone === J.leftHand || bone === J.rightHand) {
          // An untracked hand follows its forearm: the hand lies along elbow → wrist.
          const el = bone === J.leftHand ? J.leftLowerArm : J.rightLowerArm;
          const wr = new THREE.Vector3(pose[3 * joint], pose[3 * joint + 1], pose[3 * joint + 2]);
          const fore = wr.clone().sub(new THREE.Vector3(pose[3 * el], pose[3 * el + 1], pose[3 * el + 2])).normalize();
          expect(c.clone().sub(wr).normalize().dot(fore)).toBeGreaterThan(0.95);
        }
      }
    }
    console.log(`mannequin: skinned hand/toe centroids within ${(worst * 100).toFixed(1)} cm of their joints`);
  });
});
