// Exports of the study log: a JSON data file per participant (the log itself, with the configuration it
// ran under) and the long CSV that R's lme4::glmer takes as it is. Both are views of the same events, so
// the headset's copy and the experimenter's console's copy export the same data.
import { buildPlan, chosenCondition, type Step } from './plan.ts';
import { configHash, parseStudyConfig, type StudyConfig } from './config.ts';
import { dedupeEvents, deriveState, type StudyEvent } from './log.ts';

export const STUDY_DATA_FORMAT = 'coolmoves-study-data';
export const STUDY_DATA_VERSION = 1;

export interface StudyDataFile {
  format: typeof STUDY_DATA_FORMAT;
  version: number;
  participant: string;
  /** 0-based number of the participant within the configuration (drives the plan). */
  participantIndex: number;
  config: StudyConfig;
  configHash: string;
  appVersion: string;
  events: StudyEvent[];
}

export class StudyDataError extends Error {
  constructor(readonly file: string, message: string) { super(`${file}: ${message}`); this.name = 'StudyDataError'; }
}

export function makeDataFile(config: StudyConfig, participantIndex: number, participant: string, appVersion: string, events: readonly StudyEvent[]): StudyDataFile {
  return { format: STUDY_DATA_FORMAT, version: STUDY_DATA_VERSION, participant, participantIndex, config, configHash: configHash(config), appVersion, events: dedupeEvents(events) };
}

/** Reads one participant's file back, checking what the analysis relies on. */
export function parseDataFile(text: string, name = 'data file'): StudyDataFile {
  let raw: unknown;
  try { raw = JSON.parse(text); } catch (e) { throw new StudyDataError(name, `not JSON (${(e as Error).message})`); }
  const d = raw as Partial<StudyDataFile>;
  if (!d || d.format !== STUDY_DATA_FORMAT) throw new StudyDataError(name, `not a CoolMoves study data file (format ${JSON.stringify(d?.format)})`);
  if (d.version !== STUDY_DATA_VERSION) throw new StudyDataError(name, `data version ${d.version} is not supported`);
  if (typeof d.participant !== 'string' || !Number.isInteger(d.participantIndex)) throw new StudyDataError(name, 'participant or participantIndex missing');
  if (!Array.isArray(d.events)) throw new StudyDataError(name, 'events missing');
  let config: StudyConfig;
  try { config = parseStudyConfig(d.config); } catch (e) { throw new StudyDataError(name, (e as Error).message); }
  if (configHash(config) !== d.configHash) throw new StudyDataError(name, `configuration hash ${d.configHash} does not match its configuration (${configHash(config)}): the file was edited`);
  for (const [i, e] of d.events.entries()) {
    if (!e || typeof e.id !== 'string' || typeof e.type !== 'string' || !Number.isInteger(e.step) || !Number.isInteger(e.seq))
      throw new StudyDataError(name, `event ${i} is malformed`);
  }
  return { ...(d as StudyDataFile), config };
}

/** One answered item, the unit of analysis. */
export interface AnswerRow {
  participant: string; protocol: string; block: string; step: number; condition: string; activity: string;
  item: string; answer: string | number;
  /** For preference items: the condition the answer chose ('coolmoves' | 'ik'); '' otherwise. */
  chose: string;
  coolmovesSide: string;
  interrupted: boolean;
  wall: string; sessionMs: number; appVersion: string; configHash: string;
}

/** The latest answer to every item of every questionnaire, with its step's context. */
export function answerRows(d: StudyDataFile): AnswerRow[] {
  const plan = buildPlan(d.config, d.participantIndex);
  const events = dedupeEvents(d.events);
  const st = deriveState(plan, events);
  const latest = new Map<string, StudyEvent>();
  for (const e of events) if (e.type === 'answer' && e.item !== undefined) latest.set(`${e.step}/${e.item}`, e);
  const rows: AnswerRow[] = [];
  for (const e of latest.values()) {
    const s: Step | undefined = plan[e.step];
    if (!s || !s.questions) continue;
    // The block a questionnaire rates is the step before it (agency and embodiment) or the clip (crowd).
    const rated = plan[e.step - 1];
    const chose = s.questions === 'preference' && (e.value === 'A' || e.value === 'B') ? chosenCondition(s, e.value) : '';
    rows.push({
      participant: d.participant, protocol: d.config.protocol, block: s.label, step: e.step,
      condition: s.condition, activity: s.activity ?? '', item: e.item!, answer: e.value!, chose,
      coolmovesSide: s.coolmovesSide ?? '', interrupted: rated ? st.interrupted.has(rated.index) : false,
      wall: e.wall, sessionMs: Math.round(e.t), appVersion: e.appVersion, configHash: e.configHash,
    });
  }
  return rows.sort((a, b) => a.step - b.step || a.item.localeCompare(b.item));
}

const CSV_COLUMNS: (keyof AnswerRow)[] = ['participant', 'protocol', 'block', 'step', 'condition', 'activity', 'item', 'answer', 'chose', 'coolmovesSide', 'interrupted', 'wall', 'sessionMs', 'appVersion', 'configHash'];

function csvCell(v: unknown): string {
  const s = String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/** Long format: one row per answered item; `chose` is 1/0-codable for glmer (coolmoves vs ik). */
export function toCsv(rows: readonly AnswerRow[]): string {
  return [CSV_COLUMNS.join(','), ...rows.map((r) => CSV_COLUMNS.map((c) => csvCell(r[c])).join(','))].join('\n') + '\n';
}
