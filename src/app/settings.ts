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
}

export const DEFAULT_SETTINGS: Settings = {
  database: null, avatars: 'both', legs: true, mirror: true, debug: false, strength: 1, height: 1.7, armSpan: 0, family: 'walk', style: 'normal',
};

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
