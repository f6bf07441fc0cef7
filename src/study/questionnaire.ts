// The questions of the paper's three studies (IMWUT 5(2) 2021, sections 4.2–4.4), verbatim, and the
// embodiment scoring exactly as section 4.4.2 states it. Pure: the headset panel, the crowd page, the
// analysis and `npm run study:score` all read this one table.

/** The four forced-choice questions of the crowd study (4.2.1) and the third-person study (4.3.2). */
export const PREFERENCE_QUESTIONS = [
  { id: 'captures', text: 'Which avatar better captures the style of the activity?' },
  { id: 'represents', text: 'Which avatar better represents the activity movement?' },
  { id: 'upper', text: 'Which avatar better represents the upper body motion?' },
  { id: 'lower', text: 'Which avatar better represents the lower body motion?' },
] as const;
export type PreferenceQuestionId = (typeof PREFERENCE_QUESTIONS)[number]['id'];

/** The embodiment questionnaire of section 4.4.2 (after Gonzalez-Franco & Peck), answered on −3…+3. */
export const EMBODIMENT_ITEMS = [
  { id: '1A', scale: 'ownership', text: 'I felt as if the virtual body was my own.' },
  { id: '1B', scale: 'ownership', text: 'I felt as if the virtual body I saw was someone else.' },
  { id: '1C', scale: 'ownership', text: 'It seemed as if I might have more than one body.' },
  { id: '1D', scale: 'ownership', text: 'I felt as if the virtual body I saw when looking in the mirror was my own body.' },
  { id: '1E', scale: 'ownership', text: 'I felt as if the virtual body I saw when looking at myself in the mirror was another person.' },
  { id: '2A', scale: 'agency', text: 'It felt like I could control the virtual body as if it was my own body.' },
  { id: '2B', scale: 'agency', text: 'The movements of the virtual body were caused by my movements.' },
  { id: '2C', scale: 'agency', text: 'I felt as if the movements of the virtual body were influencing my own movements.' },
  { id: '2D', scale: 'agency', text: 'I felt as if the virtual body was moving by itself.' },
  { id: '3A', scale: 'location', text: 'I felt as if my body was located where I saw the virtual body.' },
  { id: '3B', scale: 'location', text: 'I felt out of my body.' },
  { id: '3C', scale: 'location', text: 'I felt as if my (real) body were drifting toward the virtual body or as if the virtual body were drifting toward my (real) body.' },
  { id: '4A', scale: 'appearance', text: "It felt as if my (real) body were turning into an 'avatar' body." },
  { id: '4B', scale: 'appearance', text: 'At some point, it felt as if my real body was starting to take on the posture of the virtual body that I saw.' },
  { id: '5A', scale: 'response', text: 'I felt that my real body could be affected by the virtual body.' },
  { id: '5B', scale: 'response', text: 'I felt as if my real body had changed.' },
] as const;
export type EmbodimentItemId = (typeof EMBODIMENT_ITEMS)[number]['id'];
export const EMBODIMENT_ITEM_IDS: readonly EmbodimentItemId[] = EMBODIMENT_ITEMS.map((i) => i.id);
export const EMBODIMENT_SCALE_MIN = -3;
export const EMBODIMENT_SCALE_MAX = 3;

export interface EmbodimentScores {
  ownership: number; agency: number; location: number; appearance: number; response: number; total: number;
}
export const EMBODIMENT_SCORE_NAMES = ['ownership', 'agency', 'location', 'appearance', 'response', 'total'] as const;

/** A questionnaire that cannot be scored: which items are missing or out of range, each named. */
export class QuestionnaireError extends Error {
  constructor(readonly problems: string[]) {
    super(`embodiment answers cannot be scored: ${problems.join('; ')}`);
    this.name = 'QuestionnaireError';
  }
}

/** Checks that every item is present and an integer in −3…+3; unknown keys are an error too (a typo). */
export function validateEmbodimentAnswers(raw: unknown): Record<EmbodimentItemId, number> {
  if (raw === null || typeof raw !== 'object' || Array.isArray(raw)) throw new QuestionnaireError(['expected a JSON object {"1A": n, …, "5B": n}']);
  const obj = raw as Record<string, unknown>;
  const problems: string[] = [];
  for (const id of EMBODIMENT_ITEM_IDS) {
    if (!(id in obj)) { problems.push(`item ${id} is missing`); continue; }
    const v = obj[id];
    if (typeof v !== 'number' || !Number.isInteger(v)) problems.push(`item ${id} must be an integer, got ${JSON.stringify(v)}`);
    else if (v < EMBODIMENT_SCALE_MIN || v > EMBODIMENT_SCALE_MAX) problems.push(`item ${id} = ${v} is outside ${EMBODIMENT_SCALE_MIN}…+${EMBODIMENT_SCALE_MAX}`);
  }
  for (const k of Object.keys(obj)) if (!(EMBODIMENT_ITEM_IDS as readonly string[]).includes(k)) problems.push(`unknown item ${JSON.stringify(k)}`);
  if (problems.length) throw new QuestionnaireError(problems);
  return obj as Record<EmbodimentItemId, number>;
}

/**
 * Section 4.4.2: Ownership = (1A − 1B) − 1C + (1D − 1E); Agency = 2A + 2B + 2C − 2D;
 * Location = 3A − 3B + 3C; Appearance = 4A + 4B; Response = 5A + 5B;
 * Total = ((Ownership/5)·2 + (Agency/4)·2 + (Location/3)·2 + Appearance/2 + Response/2)/8.
 */
export function scoreEmbodiment(raw: unknown): EmbodimentScores {
  const a = validateEmbodimentAnswers(raw);
  const ownership = (a['1A'] - a['1B']) - a['1C'] + (a['1D'] - a['1E']);
  const agency = a['2A'] + a['2B'] + a['2C'] - a['2D'];
  const location = a['3A'] - a['3B'] + a['3C'];
  const appearance = a['4A'] + a['4B'];
  const response = a['5A'] + a['5B'];
  const total = ((ownership / 5) * 2 + (agency / 4) * 2 + (location / 3) * 2 + appearance / 2 + response / 2) / 8;
  return { ownership, agency, location, appearance, response, total };
}
