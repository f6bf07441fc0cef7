// What the user chose on the panel, and the database list it is chosen from.

export type AvatarChoice = 'both' | 'coolmoves' | 'ik';

export interface Settings {
  /** Name of the active database (index.json `name`), or null before the list has loaded. */
  database: string | null;
  avatars: AvatarChoice;
  legs: boolean;
  mirror: boolean;
  debug: boolean;
  /** Accentuation strength, 0 (the IK avatar's one-to-one mapping) … 1 (full CoolMoves). */
  strength: number;
  /** Standing height in metres (floor to the top of the head). */
  height: number;
  /** Fingertip-to-fingertip arm span in metres from the T-pose calibration; 0 = not measured. */
  armSpan: number;
  /** Style family whose styles the panel lists (walk, run), and the style last chosen. */
  family: string;
  style: string;
  /** Hand offsets from the shoulders are multiplied by this before both solvers (engine/exaggerate.ts), 1…2. */
  exaggeration: number;
  /** Seated running (engine/seated.ts): the avatar stands at the standing height while the user sits. */
  seated: boolean;
  /** Head joint height measured by the seated calibration (m); 0 = the head height when seated mode began. */
  seatedHeadY: number;
  /** Seated mode's avatar moves in a bounded area (a circle) or stays on the spot. */
  seatedTravel: 'area' | 'spot';
  /** Seconds the avatar crossfades when the style or activity changes (engine/crossfade.ts). */
  crossfade: number;
  /** Let the input-energy meter pick the tired or happy style (engine/energy.ts). */
  autoMood: boolean;
  /** Foot lock (engine/foot-lock.ts): on/off, release distance (m), blend time (s); the panel's Feet row. */
  footLock: boolean;
  footRelease: number;
  footBlend: number;
}

/** The activity-list entry that lets the detector choose among every activity database (engine/auto.ts). */
export const AUTO = 'auto';

export const DEFAULT_SETTINGS: Settings = {
  database: null, avatars: 'both', legs: true, mirror: true, debug: false, strength: 1, height: 1.7, armSpan: 0, family: 'walk', style: 'normal',
  exaggeration: 1, seated: false, seatedHeadY: 0, seatedTravel: 'area', crossfade: 0.5, autoMood: false,
  footLock: true, footRelease: 0.2, footBlend: 0.2,
};

/** The slider items: id → the setting's value as a 0…1 position, and back (rounded to the slider's step). */
export const SLIDERS = {
  'slider:strength': { get: (s: Settings) => s.strength, set: (s: Settings, u: number) => { s.strength = Math.round(u * 20) / 20; }, label: (s: Settings) => `Accentuation strength  ${s.strength.toFixed(2)}` },
  'slider:exaggeration': { get: (s: Settings) => s.exaggeration - 1, set: (s: Settings, u: number) => { s.exaggeration = 1 + Math.round(u * 20) / 20; }, label: (s: Settings) => `Exaggeration  ${s.exaggeration.toFixed(2)}×` },
  'slider:crossfade': { get: (s: Settings) => s.crossfade / 2, set: (s: Settings, u: number) => { s.crossfade = Math.round(u * 20) / 10; }, label: (s: Settings) => `Crossfade  ${s.crossfade.toFixed(1)} s` },
} as const satisfies Record<string, { get: (s: Settings) => number; set: (s: Settings, u: number) => void; label: (s: Settings) => string }>;

export type SliderId = keyof typeof SLIDERS;

/** One entry of public/motiondb/index.json (docs/motiondb-format.md). */
export interface DbEntry {
  name: string;
  file: string;
  kind: 'activity' | 'style';
  activity: string;
  style: string | null;
  licence: string;
  attribution?: string;
  sources?: string[];
  windows?: number;
  clips?: number;
  /** A climbing database's ladder, measured by the ingest (src/app/ladder.ts parses it). */
  ladder?: unknown;
}

export interface DbIndex { version: number; databases: DbEntry[] }

/** True for a database whose licence forbids commercial use (the Bandai-Namco ones): show the line. */
export function needsAttribution(db: DbEntry | undefined | null): boolean {
  if (!db) return false;
  return /BY-NC|non-?commercial/i.test(db.licence ?? '') || (db.sources ?? []).some((s) => /bandai/i.test(s));
}

export function attributionLine(db: DbEntry): string {
  const who = db.attribution ?? 'Bandai Namco Research Motion Dataset (Bandai Namco Studios Inc.)';
  return `${who} · ${db.licence}`;
}

export function prettyName(db: DbEntry): string {
  if (db.kind === 'style' && db.style) return `${db.activity} · ${db.style}`;
  return db.name;
}

/** Parse and check index.json; throws with a readable message if it is not a database list. */
export function parseIndex(json: unknown): DbIndex {
  const o = json as Partial<DbIndex> | null;
  if (!o || !Array.isArray(o.databases)) throw new Error('index.json has no "databases" list');
  const databases = o.databases.filter((d): d is DbEntry =>
    !!d && typeof d.name === 'string' && typeof d.file === 'string' && (d.kind === 'activity' || d.kind === 'style'));
  return { version: Number(o.version ?? 1), databases };
}

/** The database the app starts with: ?db=, else boxing, else the first activity, else anything. */
export function defaultDatabase(index: DbIndex, wanted: string | null): string | null {
  const names = index.databases.map((d) => d.name);
  if (wanted && names.includes(wanted)) return wanted;
  if (names.includes('boxing')) return 'boxing';
  return index.databases.find((d) => d.kind === 'activity')?.name ?? names[0] ?? null;
}
