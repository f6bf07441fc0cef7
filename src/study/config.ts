// The study configuration: a versioned JSON file a researcher edits (protocol, activities, durations,
// question set, counterbalancing, participant numbering), validated with errors that name the field.
// A default per protocol reproduces the paper's timings (sections 4.2–4.4).
import { crc32 } from '../engine/crc32.ts';
import type { OrderScheme, Side } from './counterbalance.ts';

export const STUDY_CONFIG_FORMAT = 'coolmoves-study';
export const STUDY_CONFIG_VERSION = 1;

export type Protocol = 'agency' | 'embodiment' | 'crowd';
export type QuestionSet = 'preference' | 'embodiment';

export interface CrowdClip {
  id: string;
  activity: string;
  /** A WebM made by `npm run video`, or a recording to replay in the page. */
  url: string;
  /** Which side CoolMoves is on in this clip (the caller chose it when rendering). */
  coolmovesSide: Side;
}

export interface StudyConfig {
  format: typeof STUDY_CONFIG_FORMAT;
  version: number;
  name: string;
  protocol: Protocol;
  /** Participant ids are prefix + number; the number drives counterbalancing (first participant = 0 offset). */
  participants: { prefix: string; first: number };
  activities: string[];
  order: OrderScheme;
  seed: number;
  familiariseSeconds: number;
  blockSeconds: number;
  breakSeconds: number;
  questions: QuestionSet;
  /** Third person: 'counterbalanced' sides; 'fixed' keeps CoolMoves on the left. */
  sides: 'counterbalanced' | 'fixed';
  /** Restore the paper's blue CoolMoves / white IK instead of one neutral colour (unblinds colour). */
  paperColours: boolean;
  /** The embodiment study's activity (the paper: boxing before the mirror and the bag). */
  embodimentActivity: string;
  clips: CrowdClip[];
}

export class StudyConfigError extends Error {
  constructor(readonly problems: string[]) {
    super(`invalid study configuration:\n  - ${problems.join('\n  - ')}`);
    this.name = 'StudyConfigError';
  }
}

const BASE = {
  format: STUDY_CONFIG_FORMAT, version: STUDY_CONFIG_VERSION,
  participants: { prefix: 'P', first: 1 }, seed: 1, sides: 'counterbalanced', paperColours: false,
  embodimentActivity: 'boxing', clips: [] as CrowdClip[],
} as const;

/** The paper's protocols with its timings: 1 min familiarisation + ~3 min blocks (4.3.2); 8 min blocks with a 2 min break (4.4.2). */
export function defaultConfig(protocol: Protocol): StudyConfig {
  if (protocol === 'agency') return {
    ...BASE, participants: { ...BASE.participants }, clips: [], name: 'Agency, third person (paper 4.3)', protocol,
    activities: ['boxing', 'basketball', 'climbing', 'running'], order: 'latin-square',
    familiariseSeconds: 60, blockSeconds: 180, breakSeconds: 0, questions: 'preference',
  };
  if (protocol === 'embodiment') return {
    ...BASE, participants: { ...BASE.participants }, clips: [], name: 'Embodiment, first person (paper 4.4)', protocol,
    activities: ['boxing'], order: 'fixed', familiariseSeconds: 0, blockSeconds: 480, breakSeconds: 120, questions: 'embodiment',
  };
  return {
    ...BASE, participants: { ...BASE.participants }, name: 'Crowd, no agency (paper 4.2)', protocol,
    activities: ['boxing', 'basketball', 'climbing', 'running'], order: 'fixed',
    familiariseSeconds: 0, blockSeconds: 0, breakSeconds: 0, questions: 'preference', clips: [],
  };
}

const PROTOCOLS: Protocol[] = ['agency', 'embodiment', 'crowd'];
const ORDERS: OrderScheme[] = ['latin-square', 'random', 'fixed'];

/** Parses and validates a configuration (text or object); every problem is listed, not just the first. */
export function parseStudyConfig(input: string | unknown): StudyConfig {
  let raw: unknown = input;
  if (typeof input === 'string') {
    try { raw = JSON.parse(input); } catch (e) { throw new StudyConfigError([`not JSON: ${(e as Error).message}`]); }
  }
  const p: string[] = [];
  if (raw === null || typeof raw !== 'object' || Array.isArray(raw)) throw new StudyConfigError(['expected a JSON object']);
  const c = raw as Record<string, unknown>;
  if (c.format !== STUDY_CONFIG_FORMAT) p.push(`format must be "${STUDY_CONFIG_FORMAT}", got ${JSON.stringify(c.format)}`);
  if (c.version !== STUDY_CONFIG_VERSION) p.push(`version ${JSON.stringify(c.version)} is not supported (this app reads version ${STUDY_CONFIG_VERSION})`);
  if (!PROTOCOLS.includes(c.protocol as Protocol)) { p.push(`protocol must be one of ${PROTOCOLS.join(', ')}, got ${JSON.stringify(c.protocol)}`); throw new StudyConfigError(p); }
  const d = defaultConfig(c.protocol as Protocol);
  const out: StudyConfig = { ...d, ...(c as Partial<StudyConfig>) } as StudyConfig;
  const known = new Set(Object.keys(d));
  for (const k of Object.keys(c)) if (!known.has(k)) p.push(`unknown field "${k}"`);
  if (typeof out.name !== 'string' || !out.name.trim()) p.push('name must be a non-empty string');
  const pt = out.participants as unknown as Record<string, unknown>;
  if (!pt || typeof pt !== 'object') p.push('participants must be an object {prefix, first}');
  else {
    if (typeof pt.prefix !== 'string' || !/^[A-Za-z0-9_-]{0,8}$/.test(pt.prefix)) p.push('participants.prefix must be up to 8 letters, digits, _ or -');
    if (!Number.isInteger(pt.first) || (pt.first as number) < 0) p.push('participants.first must be a non-negative integer');
  }
  if (!Array.isArray(out.activities) || out.activities.length === 0 || !out.activities.every((a) => typeof a === 'string' && a))
    p.push('activities must be a non-empty list of database names');
  else if (new Set(out.activities).size !== out.activities.length) p.push('activities must not repeat');
  if (!ORDERS.includes(out.order)) p.push(`order must be one of ${ORDERS.join(', ')}, got ${JSON.stringify(out.order)}`);
  if (!Number.isInteger(out.seed)) p.push('seed must be an integer');
  for (const k of ['familiariseSeconds', 'blockSeconds', 'breakSeconds'] as const) {
    const v = out[k];
    if (typeof v !== 'number' || !Number.isFinite(v) || v < 0 || v > 3600) p.push(`${k} must be a number of seconds in 0…3600, got ${JSON.stringify(v)}`);
  }
  const wantQ: QuestionSet = out.protocol === 'embodiment' ? 'embodiment' : 'preference';
  if (out.questions !== wantQ) p.push(`questions must be "${wantQ}" for the ${out.protocol} protocol, got ${JSON.stringify(out.questions)}`);
  if (out.sides !== 'counterbalanced' && out.sides !== 'fixed') p.push('sides must be "counterbalanced" or "fixed"');
  if (typeof out.paperColours !== 'boolean') p.push('paperColours must be true or false');
  if (typeof out.embodimentActivity !== 'string' || !out.embodimentActivity) p.push('embodimentActivity must be a database name');
  if (out.protocol === 'agency' && out.blockSeconds <= 0) p.push('blockSeconds must be > 0 for the agency protocol');
  if (out.protocol === 'embodiment' && out.blockSeconds <= 0) p.push('blockSeconds must be > 0 for the embodiment protocol');
  if (!Array.isArray(out.clips)) p.push('clips must be a list');
  else {
    out.clips.forEach((cl, i) => {
      const x = cl as unknown as Record<string, unknown>;
      if (typeof x?.id !== 'string' || !x.id) p.push(`clips[${i}].id must be a non-empty string`);
      if (typeof x?.activity !== 'string' || !x.activity) p.push(`clips[${i}].activity must be a database name`);
      if (typeof x?.url !== 'string' || !x.url) p.push(`clips[${i}].url must be a URL or path`);
      if (x?.coolmovesSide !== 'left' && x?.coolmovesSide !== 'right') p.push(`clips[${i}].coolmovesSide must be "left" or "right"`);
    });
    if (out.protocol === 'crowd') {
      if (out.clips.length === 0) p.push('the crowd protocol needs at least one clip');
      const ids = out.clips.map((cl) => cl?.id);
      if (new Set(ids).size !== ids.length) p.push('clip ids must be unique');
    }
  }
  if (p.length) throw new StudyConfigError(p);
  return out;
}

/** Canonical JSON (keys sorted at every level) so that the hash does not depend on key order. */
export function canonicalJson(v: unknown): string {
  if (Array.isArray(v)) return `[${v.map(canonicalJson).join(',')}]`;
  if (v && typeof v === 'object') return `{${Object.keys(v).sort().map((k) => `${JSON.stringify(k)}:${canonicalJson((v as Record<string, unknown>)[k])}`).join(',')}}`;
  return JSON.stringify(v);
}

/** The configuration hash written beside every answer: CRC-32 of the canonical JSON, 8 hex digits. */
export function configHash(c: StudyConfig): string {
  return crc32(new TextEncoder().encode(canonicalJson(c))).toString(16).padStart(8, '0');
}

export function participantId(c: StudyConfig, index: number): string {
  return `${c.participants.prefix}${c.participants.first + index}`;
}
