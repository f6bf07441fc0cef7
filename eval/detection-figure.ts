// What Auto showed over each held-out trial, as a picture: one row per trial (its name and true activity on
// the left), a bar along a common time axis coloured by the activity shown frame by frame (DetectionTrial.runs),
// grey before the first choice. Where a trial is lost — basketball taken for climbing in its last seconds, a
// climbing half that turns into boxing — shows at a glance, which the confusion matrix only counts.
// Written by `npm run eval -- --detect` as docs/results/detection-timeline.svg.
import { escapeXml } from './charts.ts';
import type { DetectionResult } from './detect.ts';

/** Okabe–Ito hues (colour-blind safe), one per activity in the result's order. */
const PALETTE = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#F0E442', '#000000'];
const NONE = '#dddddd';

export function detectionTimelineSvg(d: DetectionResult, rate: number, caption: string): string {
  const rowH = 14, gap = 4, left = 290, right = 20, top = 46, plotW = 600;
  const seconds = d.trials.map((t) => t.runs.reduce((n, [, f]) => n + f, 0) / rate);
  const maxS = Math.max(1, ...seconds);
  const step = maxS > 30 ? 10 : maxS > 12 ? 5 : maxS > 5 ? 2 : 1;
  const W = left + plotW + right, H = top + d.trials.length * (rowH + gap) + 70;
  const x = (s: number) => left + (s / maxS) * plotW;
  const colour = (i: number) => (i < 0 ? NONE : PALETTE[i % PALETTE.length]);
  const out: string[] = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="11">`,
    `<rect width="${W}" height="${H}" fill="white"/>`,
    `<text x="${left}" y="18" font-size="14" font-weight="bold">What Auto showed over each held-out trial</text>`,
    `<text x="${left}" y="34" fill="#444">${escapeXml(`${(100 * d.accuracy).toFixed(1)} % of windows right; trials right ${d.trials.filter((t) => t.truth === t.detected).length}/${d.trials.length}`)}</text>`,
  ];
  for (let s = 0; s <= maxS + 1e-9; s += step) {
    out.push(`<line x1="${x(s).toFixed(1)}" y1="${top - 4}" x2="${x(s).toFixed(1)}" y2="${top + d.trials.length * (rowH + gap)}" stroke="#eee"/>`);
    out.push(`<text x="${x(s).toFixed(1)}" y="${top + d.trials.length * (rowH + gap) + 14}" text-anchor="middle" fill="#444">${s}</text>`);
  }
  out.push(`<text x="${left + plotW / 2}" y="${top + d.trials.length * (rowH + gap) + 28}" text-anchor="middle" fill="#444">seconds into the trial</text>`);
  d.trials.forEach((t, r) => {
    const y = top + r * (rowH + gap);
    const wrong = t.truth !== t.detected;
    // The shipped trials are named after their database (= their activity); others get their truth added.
    const label = `${t.name.startsWith(t.truth) ? t.name : `${t.name} · ${t.truth}`}${wrong ? ` → shown as ${t.detected}` : ''}`;
    out.push(`<text x="${left - 6}" y="${y + rowH - 3}" text-anchor="end"${wrong ? ' font-weight="bold"' : ''}>${escapeXml(label)}</text>`);
    let at = 0;
    for (const [a, f] of t.runs) {
      const x0 = x(at / rate), x1 = x((at + f) / rate);
      out.push(`<rect x="${x0.toFixed(2)}" y="${y}" width="${Math.max(0.5, x1 - x0).toFixed(2)}" height="${rowH}" fill="${colour(a)}"/>`);
      at += f;
    }
  });
  const ly = top + d.trials.length * (rowH + gap) + 44;
  let lx = left;
  for (const [i, name] of [...d.activities.map((a, i) => [i, a] as const), [-1, 'no choice yet'] as const]) {
    out.push(`<rect x="${lx}" y="${ly - 9}" width="10" height="10" fill="${colour(i)}"/>`, `<text x="${lx + 14}" y="${ly}">${escapeXml(name)}</text>`);
    lx += 24 + 7 * name.length;
  }
  out.push(`<text x="8" y="${H - 8}" fill="#666">${escapeXml(caption)}</text>`, '</svg>');
  return out.join('\n') + '\n';
}
