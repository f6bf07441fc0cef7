// The results JSON's stable keys (issue 10, "JSON (kept stable; checked by a script)") and their check.
//
//   node .build/eval/schema.js FILE.json    exits 1 and lists what is missing
//
// Every `conditions.<name>.<protocol>` block — top level and per activity — carries METRIC_KEYS and an
// `untuned` object with the same keys; the per-activity blocks also carry ACTIVITY_KEYS (issue 17).
// New metrics may be added freely; these may not disappear or change meaning.
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const SCHEMA = 'coolmoves-eval/2';
export const METRIC_KEYS = ['distinctCm', 'freeCm', 'upperFreeCm', 'lowerCm', 'fullCm', 'footSkateCmS', 'gtFootSkateCmS', 'jitter', 'gtJitter', 'rawHandCm', 'mpjveCmS', 'perJointCm'] as const;
export const ACTIVITY_KEYS = ['footHeightCorrLeft', 'footHeightCorrRight', 'footBelowFloorFrames'] as const;
export const PROTOCOL_NAMES = ['crossTrial', 'crossSubject', 'external'] as const;
export const INPUT_MODEL_NAMES = ['device', 'truth'] as const;

type Json = Record<string, unknown>;
const isObj = (x: unknown): x is Json => typeof x === 'object' && x !== null && !Array.isArray(x);
const isNum = (x: unknown) => typeof x === 'number' || x === null || (Array.isArray(x) && x.every((v) => typeof v === 'number' || v === null));

function checkBlock(b: unknown, where: string, keys: readonly string[], out: string[]): void {
  if (!isObj(b)) { out.push(`${where}: not an object`); return; }
  for (const k of keys) if (!(k in b) || !isNum(b[k])) out.push(`${where}.${k}: missing or not a number`);
  const u = b.untuned;
  if (!isObj(u)) { out.push(`${where}.untuned: missing`); return; }
  for (const k of keys) if (!(k in u) || !isNum(u[k])) out.push(`${where}.untuned.${k}: missing or not a number`);
}

function checkTable(t: unknown, where: string, keys: readonly string[], out: string[]): void {
  if (!isObj(t)) { out.push(`${where}: missing`); return; }
  for (const [c, byP] of Object.entries(t)) {
    if (!isObj(byP)) { out.push(`${where}.${c}: not an object`); continue; }
    for (const [p, b] of Object.entries(byP)) {
      if (!(PROTOCOL_NAMES as readonly string[]).includes(p)) { out.push(`${where}.${c}.${p}: unknown protocol`); continue; }
      checkBlock(b, `${where}.${c}.${p}`, keys, out);
    }
  }
}

/** What is missing from a results JSON (empty when it has every stable key). */
export function checkResultJson(j: unknown): string[] {
  const out: string[] = [];
  if (!isObj(j)) return ['not a JSON object'];
  if (j.schema !== SCHEMA) out.push(`schema: ${String(j.schema)}, expected ${SCHEMA}`);
  if (!(INPUT_MODEL_NAMES as readonly string[]).includes(j.inputModel as string)) out.push(`inputModel: ${String(j.inputModel)}, expected device or truth`);
  checkTable(j.conditions, 'conditions', METRIC_KEYS, out);
  if (isObj(j.conditions) && Object.keys(j.conditions).length > 0 && !('ik' in j.conditions) && !('coolmoves' in j.conditions)) out.push('conditions: neither coolmoves nor ik');
  if (!isObj(j.activities)) out.push('activities: missing');
  else for (const [a, act] of Object.entries(j.activities)) {
    if (!isObj(act)) { out.push(`activities.${a}: not an object`); continue; }
    checkTable(act.conditions, `activities.${a}.conditions`, [...METRIC_KEYS, ...ACTIVITY_KEYS], out);
  }
  return out;
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const file = process.argv[2];
  if (!file) { console.error('usage: node .build/eval/schema.js FILE.json'); process.exit(2); }
  const bad = checkResultJson(JSON.parse(readFileSync(file, 'utf8')));
  if (bad.length) { console.error(`${file}: ${bad.length} problem(s)\n  ${bad.slice(0, 40).join('\n  ')}`); process.exit(1); }
  console.log(`${file}: every stable key present`);
}
