// The studies' statistics, as a reviewer expects them: an exact binomial test of each preference against
// 50 % (4.2, 4.3), and for each embodiment score a paired Wilcoxon signed-rank test with the paired mean
// difference and its 95 % confidence interval (4.4). The distributions come from stdlib (a maintained
// statistics library), not from hand-written code.
import binomialTest from '@stdlib/stats-binomial-test';
import wilcoxon from '@stdlib/stats-wilcoxon';
import ttest from '@stdlib/stats-ttest';
import { EMBODIMENT_ITEM_IDS, EMBODIMENT_SCORE_NAMES, PREFERENCE_QUESTIONS, scoreEmbodiment, type EmbodimentScores } from './questionnaire.ts';
import type { AnswerRow } from './export.ts';

export interface PreferenceCell {
  activity: string; question: string;
  /** Answers that chose CoolMoves, out of n. */
  coolmoves: number; n: number; share: number;
  /** Exact two-sided binomial test against p = 0.5 (null when n = 0). */
  pValue: number | null;
}

export interface EmbodimentComparison {
  score: string;
  /** Participants with both conditions complete. */
  n: number;
  meanCoolMoves: number; meanIk: number;
  /** Mean of (CoolMoves − IK) over participants, and its 95 % CI from the paired t distribution. */
  meanDifference: number; ci95: [number, number] | null;
  /** Two-sided paired Wilcoxon signed-rank test (null when every difference is zero or n < 2). */
  wilcoxonP: number | null; wilcoxonStatistic: number | null;
}

export interface StudyAnalysis {
  participants: string[];
  preferences: { agency: PreferenceCell[]; crowd: PreferenceCell[] };
  embodiment: { perParticipant: Array<{ participant: string; condition: string; scores: EmbodimentScores }>; comparisons: EmbodimentComparison[] };
}

function preferenceCells(rows: readonly AnswerRow[]): PreferenceCell[] {
  const pref = rows.filter((r) => r.chose === 'coolmoves' || r.chose === 'ik');
  const activities = [...new Set(pref.map((r) => r.activity))].sort();
  const cells: PreferenceCell[] = [];
  for (const activity of [...activities, 'all']) {
    for (const q of PREFERENCE_QUESTIONS) {
      const sel = pref.filter((r) => r.item === q.id && (activity === 'all' || r.activity === activity));
      const k = sel.filter((r) => r.chose === 'coolmoves').length;
      const n = sel.length;
      cells.push({ activity, question: q.id, coolmoves: k, n, share: n ? k / n : NaN, pValue: n ? binomialTest(k, n, { p: 0.5, alternative: 'two-sided' }).pValue : null });
    }
  }
  return cells;
}

function embodimentScores(rows: readonly AnswerRow[]) {
  const by = new Map<string, Record<string, number>>();
  for (const r of rows) {
    if (r.protocol !== 'embodiment' || !(EMBODIMENT_ITEM_IDS as readonly string[]).includes(r.item)) continue;
    const key = `${r.participant}\u0000${r.condition}`;
    let m = by.get(key);
    if (!m) by.set(key, (m = {}));
    m[r.item] = Number(r.answer);
  }
  const out: Array<{ participant: string; condition: string; scores: EmbodimentScores }> = [];
  for (const [key, answers] of by) {
    const [participant, condition] = key.split('\u0000');
    if (EMBODIMENT_ITEM_IDS.every((i) => i in answers)) out.push({ participant, condition, scores: scoreEmbodiment(answers) });
  }
  return out.sort((a, b) => a.participant.localeCompare(b.participant) || a.condition.localeCompare(b.condition));
}

function compare(per: ReturnType<typeof embodimentScores>): EmbodimentComparison[] {
  const cm = new Map(per.filter((p) => p.condition === 'coolmoves').map((p) => [p.participant, p.scores]));
  const ik = new Map(per.filter((p) => p.condition === 'ik').map((p) => [p.participant, p.scores]));
  const both = [...cm.keys()].filter((p) => ik.has(p)).sort();
  return EMBODIMENT_SCORE_NAMES.map((score) => {
    const x = both.map((p) => cm.get(p)![score]);
    const y = both.map((p) => ik.get(p)![score]);
    const n = both.length;
    const mean = (a: number[]) => (a.length ? a.reduce((s, v) => s + v, 0) / a.length : NaN);
    const d = x.map((v, i) => v - y[i]);
    let ci95: [number, number] | null = null;
    if (n >= 2 && d.some((v) => v !== d[0])) {
      const t = ttest(x, y, { alpha: 0.05 });
      ci95 = [t.ci[0], t.ci[1]];
    } else if (n >= 1) ci95 = [d[0] ?? NaN, d[0] ?? NaN];
    let wilcoxonP: number | null = null, wilcoxonStatistic: number | null = null;
    if (n >= 2 && d.some((v) => v !== 0)) {
      const w = wilcoxon(x, y, { alternative: 'two-sided' });
      wilcoxonP = w.pValue; wilcoxonStatistic = w.statistic;
    }
    return { score, n, meanCoolMoves: mean(x), meanIk: mean(y), meanDifference: mean(d), ci95, wilcoxonP, wilcoxonStatistic };
  });
}

export function analyse(rows: readonly AnswerRow[]): StudyAnalysis {
  const per = embodimentScores(rows);
  return {
    participants: [...new Set(rows.map((r) => r.participant))].sort(),
    preferences: {
      agency: preferenceCells(rows.filter((r) => r.protocol === 'agency')),
      crowd: preferenceCells(rows.filter((r) => r.protocol === 'crowd')),
    },
    embodiment: { perParticipant: per, comparisons: compare(per) },
  };
}
