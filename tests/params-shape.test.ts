// The engine's parameter copies share one hidden class (accentuate.ts, ParamsRecord). Copies made by object
// spread took their layout from when they were made, so with two engines in one process every parameter read in
// the frame path was polymorphic and boxed its number: 850 B a frame in `npm run bench`. V8 shows hidden classes
// only through its natives syntax, switched on here for the functions this file compiles after it.
import { describe, expect, it } from 'vitest';
import { setFlagsFromString } from 'node:v8';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';

setFlagsFromString('--allow-natives-syntax');
const sameMap = new Function('a', 'b', 'return %HaveSameMap(a, b);') as (a: object, b: object) => boolean;
const db = () => readMotionDatabase(readFileSync(join(__dirname, 'vectors', 'tiny.cmdb')));

describe('parameter records', () => {
  it('every engine\'s parameters have one hidden class: made early or late, with other overrides, after setParams', () => {
    // The first copies are made before V8 has finished tracking the allocation site's slack: the case that split.
    const first = createEngine(db(), { params: { kLeft: 8 } });
    const many = Array.from({ length: 12 }, (_, i) => createEngine(db(), { params: { kRight: 4 + i, strength: 0.5 + i / 40 } }));
    const brute = createEngine(db(), { params: { kLeft: 20, kRight: 20 }, backend: 'brute' });
    brute.setParams({ footLock: false, alignStrength: 0.25 });
    const params = (e: { accentuator: object }) => (e.accentuator as unknown as { params: object }).params;
    for (const e of [...many, brute]) expect(sameMap(params(first), params(e))).toBe(true);
  });

  it('the check itself can fail: objects of different layouts do not share one', () => {
    const make = (src: object) => ({ ...src });
    const a = make({ x: 1, y: 2, z: 3, w: 4, v: 5 });
    const b = make({ x: 1.5, y: 'two', z: 3, w: 4, v: 5 });
    expect(sameMap(a, b)).toBe(false);
  });
});
