// The panel's foot-lock row: on/off, the release distance and the blend time (engine/foot-lock.ts), sent to
// the Worker through the same setParams path as the strength. The debug overlay shows each foot's state.
import type { PanelRow } from './panel.ts';
import type { Settings } from './settings.ts';
import { DEFAULT_FOOT_LOCK, type FootLockParams } from '../engine/foot-lock.ts';

/** The choices the row cycles through (the engine's defaults among them). */
export const RELEASE_CHOICES = [0.05, 0.1, 0.2] as const;
export const BLEND_CHOICES = [0.1, 0.2, 0.4] as const;

export type FootSettings = Pick<Settings, 'footLock' | 'footRelease' | 'footBlend'>;

export const DEFAULT_FOOT_SETTINGS: FootSettings = {
  footLock: DEFAULT_FOOT_LOCK.footLock, footRelease: DEFAULT_FOOT_LOCK.footReleaseDistance, footBlend: DEFAULT_FOOT_LOCK.footBlendSeconds,
};

/** The engine parameters these settings stand for. */
export function footParams(s: FootSettings): Partial<FootLockParams> {
  return { footLock: s.footLock, footReleaseDistance: s.footRelease, footBlendSeconds: s.footBlend };
}

/** The row as the panel draws it (its item ids start with "foot:"). */
export function footRow(s: FootSettings): PanelRow {
  return {
    label: 'Feet',
    items: [
      { id: 'foot:lock', label: `Foot lock ${s.footLock ? 'on' : 'off'}`, active: s.footLock },
      { id: 'foot:release', label: `release ${Math.round(s.footRelease * 100)} cm`, enabled: s.footLock },
      { id: 'foot:blend', label: `blend ${s.footBlend.toFixed(1)} s`, enabled: s.footLock },
    ],
  };
}

const next = <T extends number>(choices: readonly T[], v: number): T => choices[(choices.findIndex((c) => Math.abs(c - v) < 1e-9) + 1) % choices.length];

/** A "foot:" item was chosen: toggles the lock or steps a value to the next choice. */
export function applyFootControl(id: string, s: FootSettings): void {
  if (id === 'foot:lock') s.footLock = !s.footLock;
  else if (id === 'foot:release') s.footRelease = next(RELEASE_CHOICES, s.footRelease);
  else if (id === 'foot:blend') s.footBlend = next(BLEND_CHOICES, s.footBlend);
}
