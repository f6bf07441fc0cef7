// The paper's study figures as plain SVG strings (no DOM, so the CLI and the results page share them):
// Figures 5 and 7 — the share of answers preferring CoolMoves (blue) vs IK (white) per activity and
// question — and Figure 8 — the embodiment scores per condition with 95 % intervals of the mean.
import type { EmbodimentComparison, PreferenceCell, StudyAnalysis } from './analysis.ts';
import { PREFERENCE_QUESTIONS } from './questionnaire.ts';

const BLUE = '#3d8bfd', WHITE = '#f2f2f2', INK = '#222', GRID = '#ccc';
const esc = (s: string) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;');
const fmtP = (p: number | null) => (p === null ? 'n/a' : p < 0.001 ? 'p<.001' : `p=${p.toFixed(3)}`);

/** One stacked horizontal bar per (activity, question): CoolMoves share from the left, IK the rest. */
export function preferenceChart(cells: readonly PreferenceCell[], title: string): string {
  const activities = [...new Set(cells.map((c) => c.activity))];
  const qs = PREFERENCE_QUESTIONS.map((q) => q.id);
  const rowH = 18, groupGap = 14, left = 190, barW = 360, top = 48;
  const h = top + activities.length * (qs.length * rowH + groupGap) + 30;
  const w = left + barW + 150;
  const out: string[] = [`<svg xmlns="http://www.w3.org/2000/svg" width="${w}" height="${h}" viewBox="0 0 ${w} ${h}" font-family="sans-serif" font-size="12">`,
    `<rect width="100%" height="100%" fill="white"/>`, `<text x="10" y="20" font-size="15" fill="${INK}">${esc(title)}</text>`,
    `<rect x="${left}" y="28" width="12" height="12" fill="${BLUE}"/><text x="${left + 16}" y="38">CoolMoves</text>`,
    `<rect x="${left + 100}" y="28" width="12" height="12" fill="${WHITE}" stroke="${INK}"/><text x="${left + 116}" y="38">IK</text>`];
  let y = top;
  for (const a of activities) {
    out.push(`<text x="10" y="${y + 12}" font-weight="bold">${esc(a)}</text>`);
    for (const q of qs) {
      const c = cells.find((x) => x.activity === a && x.question === q);
      const share = c && c.n ? c.share : 0;
      out.push(`<text x="${left - 8}" y="${y + 13}" text-anchor="end">${esc(q)}</text>`);
      out.push(`<rect x="${left}" y="${y + 2}" width="${barW}" height="${rowH - 4}" fill="${WHITE}" stroke="${INK}" stroke-width="0.5"/>`);
      if (c && c.n) out.push(`<rect x="${left}" y="${y + 2}" width="${(barW * share).toFixed(1)}" height="${rowH - 4}" fill="${BLUE}"/>`);
      out.push(`<text x="${left + barW + 6}" y="${y + 13}">${c && c.n ? `${Math.round(share * 100)} % of ${c.n}, ${fmtP(c.pValue)}` : 'no answers'}</text>`);
      y += rowH;
    }
    y += groupGap;
  }
  out.push(`<line x1="${left + barW / 2}" y1="${top - 4}" x2="${left + barW / 2}" y2="${y - groupGap}" stroke="${GRID}" stroke-dasharray="3,3"/>`);
  out.push('</svg>');
  return out.join('\n');
}

/** Grouped bars per score (CoolMoves, IK) with the paired difference's CI and Wilcoxon p written below. */
export function embodimentChart(an: StudyAnalysis, title: string): string {
  const comps: readonly EmbodimentComparison[] = an.embodiment.comparisons;
  const per = an.embodiment.perParticipant;
  const vals = per.flatMap((p) => Object.values(p.scores));
  const lo = Math.min(-1, ...vals), hi = Math.max(1, ...vals);
  const W = 720, H = 330, left = 50, bottom = 260, top = 40, plotH = bottom - top;
  const yOf = (v: number) => bottom - ((v - lo) / (hi - lo)) * plotH;
  const groupW = (W - left - 20) / comps.length;
  const out: string[] = [`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="12">`,
    `<rect width="100%" height="100%" fill="white"/>`, `<text x="10" y="20" font-size="15">${esc(title)}</text>`,
    `<line x1="${left}" y1="${yOf(0)}" x2="${W - 20}" y2="${yOf(0)}" stroke="${INK}"/>`,
    `<text x="${left - 6}" y="${yOf(hi) + 4}" text-anchor="end">${hi.toFixed(1)}</text><text x="${left - 6}" y="${yOf(0) + 4}" text-anchor="end">0</text><text x="${left - 6}" y="${yOf(lo) + 4}" text-anchor="end">${lo.toFixed(1)}</text>`];
  comps.forEach((c, i) => {
    const x0 = left + i * groupW + groupW * 0.15, bw = groupW * 0.33;
    const bar = (x: number, cond: 'coolmoves' | 'ik', mean: number, fill: string) => {
      const vs = per.filter((p) => p.condition === cond).map((p) => p.scores[c.score as keyof typeof p.scores]);
      if (!vs.length) return;
      const y1 = yOf(Math.max(0, mean)), y2 = yOf(Math.min(0, mean));
      out.push(`<rect x="${x.toFixed(1)}" y="${y1.toFixed(1)}" width="${bw.toFixed(1)}" height="${Math.max(0.5, y2 - y1).toFixed(1)}" fill="${fill}" stroke="${INK}" stroke-width="0.6"/>`);
      for (const v of vs) out.push(`<circle cx="${(x + bw / 2).toFixed(1)}" cy="${yOf(v).toFixed(1)}" r="2" fill="${INK}" fill-opacity="0.5"/>`);
    };
    bar(x0, 'coolmoves', c.meanCoolMoves, BLUE);
    bar(x0 + bw, 'ik', c.meanIk, WHITE);
    out.push(`<text x="${(x0 + bw).toFixed(1)}" y="${bottom + 18}" text-anchor="middle">${esc(c.score)}</text>`);
    const ci = c.ci95 ? `Δ ${c.meanDifference.toFixed(2)} [${c.ci95[0].toFixed(2)}, ${c.ci95[1].toFixed(2)}]` : 'Δ n/a';
    out.push(`<text x="${(x0 + bw).toFixed(1)}" y="${bottom + 34}" text-anchor="middle" font-size="10">${esc(ci)}</text>`);
    out.push(`<text x="${(x0 + bw).toFixed(1)}" y="${bottom + 48}" text-anchor="middle" font-size="10">Wilcoxon ${fmtP(c.wilcoxonP)}, n=${c.n}</text>`);
  });
  out.push(`<rect x="${W - 200}" y="10" width="12" height="12" fill="${BLUE}"/><text x="${W - 184}" y="20">CoolMoves</text><rect x="${W - 110}" y="10" width="12" height="12" fill="${WHITE}" stroke="${INK}"/><text x="${W - 94}" y="20">IK</text>`);
  out.push('</svg>');
  return out.join('\n');
}
