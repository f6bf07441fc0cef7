// Agreement with the Python ingest through the shared vectors in tests/vectors/ (see its README):
// the reader against tiny.expected.json, the featurisation against features.json, both through the
// pure functions and through the LiveFeaturiser fed the same samples as 90 Hz frames.
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { computeFeature, LiveFeaturiser, normaliseFeature, projectPca, rotateByInverseYaw, yawOfQuat } from '../src/engine/features.ts';
import { inspectMotionDatabase, readMotionDatabase } from '../src/engine/motiondb.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { withMirroredWindows } from '../src/engine/mirror.ts';
import { createInputFrame, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME } from '../src/engine/types.ts';

const DIR = join(import.meta.dirname, 'vectors');
const TINY = join(DIR, 'tiny.cmdb'), EXPECTED = join(DIR, 'tiny.expected.json'), FEATURES = join(DIR, 'features.json');
const have = existsSync(TINY) && existsSync(EXPECTED);
const haveFeatures = have && existsSync(FEATURES);

/** Largest absolute difference, and largest difference relative to max(|expected|, 1). */
function diff(actual: ArrayLike<number>, expected: ArrayLike<number>): { abs: number; rel: number; at: number } {
  expect(actual.length).toBe(expected.length);
  let abs = 0, rel = 0, at = -1;
  for (let i = 0; i < expected.length; i++) {
    const d = Math.abs(actual[i] - expected[i]);
    if (!(d <= abs)) { abs = d; at = i; }
    rel = Math.max(rel, d / Math.max(Math.abs(expected[i]), 1));
  }
  return { abs, rel, at };
}

const worst: Record<string, number> = {};
function within(what: string, actual: ArrayLike<number>, expected: ArrayLike<number>, tol: number, relative = false): void {
  const d = diff(actual, expected);
  const v = relative ? d.rel : d.abs;
  worst[what] = Math.max(worst[what] ?? 0, v);
  expect(v, `${what}: ${relative ? 'relative' : 'absolute'} difference ${v} at ${d.at} (got ${actual[d.at]}, want ${expected[d.at]})`).toBeLessThanOrEqual(tol);
}

describe.skipIf(!have)(`tiny.cmdb against tiny.expected.json${have ? '' : ' (skipped: vectors not generated yet)'}`, () => {
  const bytes = have ? new Uint8Array(readFileSync(TINY)) : new Uint8Array(0);
  const exp = have ? JSON.parse(readFileSync(EXPECTED, 'utf8')) : {};
  const db = have ? readMotionDatabase(bytes) : (null as unknown as MotionDatabase);

  it('counts, clips, META subset, layout and checksum', () => {
    expect(db.windows).toBe(exp.windows);
    expect(db.frames).toBe(exp.frames);
    expect(db.meta.featureDims).toBe(exp.featureDims);
    expect(db.meta.pcaDims).toBe(exp.pcaDims);
    expect(db.left.pcaDims).toBe(exp.pcaDims);
    expect(db.meta.clips.map((c) => c.name)).toEqual(exp.clips);
    for (const [k, v] of Object.entries(exp.meta as Record<string, unknown>)) expect(db.meta[k], `META.${k}`).toEqual(v);
    const layout = inspectMotionDatabase(bytes);
    expect(layout.sections.map((s) => s.tag)).toEqual(exp.sectionTags);
    if (exp.fileBytes !== undefined) expect(layout.fileBytes).toBe(exp.fileBytes);
    expect(layout.crc32).toBe(exp.crc32);
  });

  for (const key of ['firstWindow', 'lastWindow'] as const) {
    it(`${key}: record, features and PCA rows (within 1e-6; the file's float32 values exactly)`, () => {
      const w = exp[key];
      const i = w.index ?? (key === 'firstWindow' ? 0 : db.windows - 1);
      expect([db.windowSubject[i], db.windowClip[i], db.windowFrame[i]]).toEqual([w.subject, w.clip, w.frame]);
      expect(db.windowAug[i]).toBeCloseTo(w.aug, 6);
      const D = db.left.dims, P = db.left.pcaDims;
      within('window features', db.left.features.subarray(i * D, (i + 1) * D), w.left, 1e-6);
      within('window features', db.right.features.subarray(i * D, (i + 1) * D), w.right, 1e-6);
      within('window PCA', db.left.projected.subarray(i * P, (i + 1) * P), w.leftPca, 1e-6);
      if (w.rightPca) within('window PCA', db.right.projected.subarray(i * P, (i + 1) * P), w.rightPca, 1e-6);
    });
  }

  it('first and last pose and head rows, left normalisation', () => {
    const F = db.frames;
    within('poses', db.poses.subarray(0, 63), exp.firstPose, 1e-6);
    within('poses', db.poses.subarray((F - 1) * 63, F * 63), exp.lastPose, 1e-6);
    within('head', db.head.subarray(0, 7), exp.firstHead, 1e-6);
    if (exp.lastHead) within('head', db.head.subarray((F - 1) * 7, F * 7), exp.lastHead, 1e-6);
    if (exp.norm) {
      within('norm', db.left.offset, exp.norm.leftOffset, 1e-6);
      within('norm', db.left.scale, exp.norm.leftScale, 1e-6);
    }
  });

  it('CONT: the foot-contact bits of every pose row, exactly (and mirrored rows with the feet swapped)', () => {
    expect(exp.contactPoints).toEqual(['leftFoot', 'leftToes', 'rightFoot', 'rightToes']);
    expect(Array.from(db.contacts ?? [])).toEqual(exp.contacts);
    // The vector has contacts on both feet, so a swapped bit order would show.
    expect(exp.contacts.some((v: number) => v & 1) && exp.contacts.some((v: number) => v & 4)).toBe(true);
    const mirrored = withMirroredWindows(db);
    const F = db.frames;
    for (let r = 0; r < F; r++) {
      const v = exp.contacts[r];
      expect(mirrored.contacts![F + r]).toBe(((v & 1) << 2) | ((v & 2) << 2) | ((v & 4) >> 2) | ((v & 8) >> 2));
    }
  });

  it('reports the largest differences', () => {
    console.log('tiny.cmdb vs tiny.expected.json, max |diff|:', JSON.stringify(worst));
    for (const v of Object.values(worst)) expect(v).toBeLessThanOrEqual(1e-6);
  });
});

interface FeatureCase {
  name: string;
  featureFrame?: 'head' | 'headYaw';
  head: number[][];
  hand: number[][];
  headQuat?: number[];
  headYaw?: number | number[];
  raw: number[];
  normalised: number[];
  pca: number[];
}

describe.skipIf(!haveFeatures)(`features.json${haveFeatures ? '' : ' (skipped: vectors not generated yet)'}`, () => {
  const vec = haveFeatures ? JSON.parse(readFileSync(FEATURES, 'utf8')) : { cases: [] };
  const db = haveFeatures ? readMotionDatabase(new Uint8Array(readFileSync(TINY))) : (null as unknown as MotionDatabase);
  const fs: number = vec.sampleRate ?? 90;
  const cases: FeatureCase[] = vec.cases;
  const frameOf = (c: FeatureCase) => c.featureFrame ?? vec.featureFrame ?? 'head';
  const lastYaw = (c: FeatureCase): number => (Array.isArray(c.headYaw) ? c.headYaw[c.headYaw.length - 1] : (c.headYaw as number));
  const local: Record<string, number> = {};
  const note = (k: string, v: number) => { local[k] = Math.max(local[k] ?? 0, v); };

  it('has cases, including a headYaw one', () => {
    expect(cases.length).toBeGreaterThan(0);
    expect(cases.some((c) => frameOf(c) === 'headYaw')).toBe(true);
  });

  for (const c of cases) {
    it(`${c.name} [${frameOf(c)}]: pure functions — raw within 1e-5 relative, normalised and PCA within 1e-4`, () => {
      const pos = new Float64Array(27);
      for (let i = 0; i < 9; i++) for (let k = 0; k < 3; k++) pos[3 * i + k] = c.hand[i][k] - c.head[i][k];
      if (frameOf(c) === 'headYaw') {
        const yaw = lastYaw(c);
        if (c.headQuat) {
          // Our yaw of the given orientation must be the yaw the Python side used.
          const ours = yawOfQuat(c.headQuat[0], c.headQuat[1], c.headQuat[2], c.headQuat[3]);
          note('yaw', Math.abs(ours - yaw));
          expect(ours).toBeCloseTo(yaw, 9);
        }
        rotateByInverseYaw(pos, yaw);
      }
      const raw = new Float64Array(81), norm = new Float64Array(81), pca = new Float64Array(db.left.pcaDims);
      computeFeature(pos, fs, raw);
      normaliseFeature(raw, db.left.offset, db.left.scale, norm);
      projectPca(norm, db.left.pcaMean, db.left.pcaComponents, db.left.pcaDims, pca);
      const r = diff(raw, c.raw), n = diff(norm, c.normalised), p = diff(pca, c.pca);
      note('raw rel', r.rel); note('normalised abs', n.abs); note('pca abs', p.abs);
      within('raw', raw, c.raw, 1e-5, true);
      within('normalised', norm, c.normalised, 1e-4);
      within('pca', pca, c.pca, 1e-4);
    });

    it(`${c.name} [${frameOf(c)}]: LiveFeaturiser fed the samples as 90 Hz frames agrees too`, () => {
      const f = LiveFeaturiser.forDatabase(db);
      // The database is "head"-frame; the headYaw cases need a featuriser in that frame with the same normalisation.
      const live = frameOf(c) === db.meta.featureFrame ? f : new LiveFeaturiser({ sampleRate: fs, featureFrame: frameOf(c) });
      if (live !== f) live.setNormalisation(db.left, db.right);
      const frame = createInputFrame();
      const q = c.headQuat ?? (frameOf(c) === 'headYaw' ? [0, Math.sin(lastYaw(c) / 2), 0, Math.cos(lastYaw(c) / 2)] : [0, 0, 0, 1]);
      for (let i = 0; i < 9; i++) {
        frame[IN_TIME] = 100 + i / fs;
        frame.set(c.head[i], IN_HEAD_POS);
        frame.set(q, IN_HEAD_QUAT);
        frame.set(c.hand[i], IN_LEFT_POS);
        frame.set(c.hand[i], IN_RIGHT_POS);
        frame[IN_LEFT_TRACKED] = 1;
        frame[IN_RIGHT_TRACKED] = 1;
        live.update(frame);
      }
      const out = live.output;
      expect(out.complete && out.left.tracked).toBe(true);
      const r = diff(out.left.raw, c.raw), n = diff(out.left.normalised, c.normalised), p = diff(out.left.pca, c.pca);
      note('live raw rel', r.rel); note('live normalised abs', n.abs); note('live pca abs', p.abs);
      within('live raw', out.left.raw, c.raw, 1e-5, true);
      within('live normalised', out.left.normalised, c.normalised, 1e-4);
      within('live pca', out.left.pca, c.pca, 1e-4);
    });
  }

  it('the tiny-window case reproduces FTLH row 1 within quantisation plus the error of its 6-decimal inputs', () => {
    const c = cases.find((x) => /tiny/.test(x.name));
    expect(c, 'a case built from tiny.cmdb window 1').toBeDefined();
    const row = db.left.features.subarray(81, 162);
    const quant = (db.meta.quantisation as { featureMaxError?: number } | undefined)?.featureMaxError ?? 1e-3;
    // The first vectors wrote this case's head and hand rounded to 6 decimals, so hand − head was off by
    // up to 1e-6 m per coordinate. The feature is linear in the positions: dim d can then be off by
    // 1e-6 · Σ_j |∂f_d/∂p_j|, which the gradient operator amplifies by up to ~fs² in the accelerations.
    // That bound is added to the quantisation error only if the inputs are in fact rounded.
    const rounded = [...c!.head, ...c!.hand].flat().every((v) => Math.abs(v * 1e6 - Math.round(v * 1e6)) < 1e-6);
    const inputError = rounded ? 1e-6 : 1e-12;
    const gain = new Float64Array(81), unit = new Float64Array(27), col = new Float64Array(81);
    for (let j = 0; j < 27; j++) {
      unit.fill(0); unit[j] = 1;
      computeFeature(unit, fs, col);
      for (let d = 0; d < 81; d++) gain[d] += Math.abs(col[d]);
    }
    let worstExcess = -Infinity, worstQuantOnly = 0;
    for (let d = 0; d < 81; d++) {
      const e = Math.abs(c!.normalised[d] - row[d]);
      worstQuantOnly = Math.max(worstQuantOnly, e);
      worstExcess = Math.max(worstExcess, e - (quant + (inputError * gain[d]) / db.left.scale[d]));
    }
    note('tiny window vs FTLH row 1', worstQuantOnly);
    note(rounded ? 'tiny window inputs rounded to 6 decimals' : 'tiny window inputs at full precision', 1);
    expect(worstExcess).toBeLessThanOrEqual(1e-9);
  });

  it('reports the largest differences', () => {
    console.log('features.json, largest differences:', JSON.stringify(local));
  });
});
