#!/usr/bin/env node
// Before/after benchmark of the whole engine frame in ONE process: the working tree's engine against a git
// ref's (default: main), built side by side and run in interleaved blocks, so a loaded machine slows both
// alike and the ratio stays meaningful. Usage: node scripts/bench-ab.mjs [--ref REF] [--db NAME]
//   [--frames N] [--rounds R]
// Prints the whole frame (accentuation engine) and the IK solve, median per side and after/before.
import { execFileSync } from 'node:child_process';
import { mkdirSync, rmSync, symlinkSync, existsSync, readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = { ref: 'main', db: 'basketball', frames: 4000, rounds: 6 };
for (let i = 2; i < process.argv.length; i++) {
  const k = process.argv[i].replace(/^--/, '');
  if (!(k in args)) { console.error(`unknown argument ${process.argv[i]}`); process.exit(2); }
  args[k] = typeof args[k] === 'number' ? Number(process.argv[++i]) : process.argv[++i];
}

// Build both: the working tree into .build, the ref's engine + bench into .build-ab/<ref>.
const tsc = join(root, 'node_modules', '.bin', 'tsc');
execFileSync(tsc, ['-p', join(root, 'tsconfig.node.json')], { stdio: 'inherit' });
const refDir = join(root, '.build-ab', args.ref.replace(/[^\w.-]/g, '_'));
rmSync(refDir, { recursive: true, force: true });
mkdirSync(refDir, { recursive: true });
// All of src: the eval and bench import the stream, recording and relay modules too.
const tar = execFileSync('git', ['-C', root, 'archive', args.ref, 'src', 'bench', 'eval', 'tsconfig.node.json'], { maxBuffer: 1 << 30 });
execFileSync('tar', ['-x', '-C', refDir], { input: tar });
if (!existsSync(join(refDir, 'node_modules'))) symlinkSync(join(root, 'node_modules'), join(refDir, 'node_modules'));
execFileSync(tsc, ['-p', join(refDir, 'tsconfig.node.json')], { stdio: 'inherit' });

async function load(base) {
  const m = (p) => import(pathToFileURL(join(base, p)).href);
  const [{ readMotionDatabase }, { createEngine }, replay, { IkSolver }, types, skel] = await Promise.all([
    m('src/engine/motiondb.js'), m('src/engine/session.js'), m('src/engine/replay.js'), m('src/engine/ik/index.js'),
    m('src/engine/types.js'), m('src/engine/skeleton.js')]);
  return { readMotionDatabase, createEngine, replay, IkSolver, types, skel };
}
const sides = { before: await load(join(refDir, '.build')), after: await load(join(root, '.build')) };
const index = JSON.parse(readFileSync(join(root, 'public', 'motiondb', 'index.json'), 'utf8'));
const entry = index.databases.find((d) => d.name === args.db);
if (!entry) { console.error(`no database ${args.db}`); process.exit(2); }
const bytes = readFileSync(join(root, 'public', 'motiondb', entry.file));

const state = {};
for (const [name, s] of Object.entries(sides)) {
  const db = s.readMotionDatabase(bytes);
  const engine = s.createEngine(db);
  const clip = s.replay.longestClip(db);
  state[name] = {
    s, db, engine, clip, ik: new s.IkSolver(), input: s.types.createInputFrame(),
    out: new Float32Array(s.skel.POSE_FLOATS), frame: [], ikt: [], step: 0, sink: 0,
  };
}

function block(st, n) {
  const solver = st.engine.solver ?? st.engine;
  for (let i = 0; i < n; i++) {
    st.s.replay.pingPongFrame(st.db, st.clip, st.step++, st.input);
    let t0 = performance.now();
    solver.solve(st.input, st.out);
    let t1 = performance.now();
    st.frame.push(t1 - t0);
    st.sink += st.out[0];
    t0 = performance.now();
    st.ik.solve(st.input, st.out);
    t1 = performance.now();
    st.ikt.push(t1 - t0);
  }
}
// Warm both up, then alternate blocks (the order flips every round).
block(state.before, 2000); block(state.after, 2000);
for (const st of Object.values(state)) { st.frame.length = 0; st.ikt.length = 0; }
for (let r = 0; r < args.rounds; r++) {
  const order = r % 2 ? ['after', 'before'] : ['before', 'after'];
  for (const k of order) block(state[k], args.frames);
}
const median = (a) => { const s = Float64Array.from(a).sort(); return s[s.length >> 1]; };
console.log(`bench-ab: ${args.db}, ${args.rounds} interleaved rounds × ${args.frames} frames per side, before = ${args.ref}, after = working tree`);
const fb = median(state.before.frame), fa = median(state.after.frame);
const ib = median(state.before.ikt), ia = median(state.after.ikt);
console.log(`whole frame  before ${(fb * 1000).toFixed(1)} µs  after ${(fa * 1000).toFixed(1)} µs  after/before ${(fa / fb).toFixed(3)}`);
console.log(`IK solve     before ${(ib * 1000).toFixed(1)} µs  after ${(ia * 1000).toFixed(1)} µs  after/before ${(ia / ib).toFixed(3)}`);
