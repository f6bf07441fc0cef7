// The study configuration this browser runs: set on the results page ("Use in this browser"), read by the
// headset's study mode. localStorage is enough for one small JSON document and survives a reload.
import { parseStudyConfig, type StudyConfig } from '../../study/config.ts';

const KEY = 'coolmoves.study.config';

export function saveActiveConfig(c: StudyConfig): void { localStorage.setItem(KEY, JSON.stringify(c)); }

/** The active configuration, or null; an invalid stored one throws the validation error (never silently replaced). */
export function loadActiveConfig(): StudyConfig | null {
  const t = localStorage.getItem(KEY);
  return t ? parseStudyConfig(t) : null;
}

/** A configuration from a URL (`?config=URL`), validated. */
export async function fetchConfig(url: string): Promise<StudyConfig> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`could not load the study configuration ${url}: HTTP ${r.status}`);
  return parseStudyConfig(await r.text());
}

/** Saves a file to the user's disk (the browser's download). */
export function download(name: string, text: string, type = 'application/json'): void {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}
