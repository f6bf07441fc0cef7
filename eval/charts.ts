// Hand-written SVG bar charts in the manner of the paper's Figure 4: grouped bars, one colour per series,
// a y axis with gridlines and tick labels, category labels, a title and a legend. No chart library.

export interface BarSeries {
  name: string;
  colour: string;
  /** One value per group; null or NaN leaves a gap (and writes "n/a"). */
  values: readonly (number | null)[];
}

export interface BarChart {
  title: string;
  subtitle?: string;
  yLabel: string;
  groups: readonly string[];
  series: readonly BarSeries[];
  /** Decimals of the value printed on each bar. */
  decimals?: number;
  width?: number;
  height?: number;
}

/** The condition colours (colour-blind-safe Okabe–Ito hues). */
export const CONDITION_COLOURS: Record<string, string> = {
  coolmoves: '#0072B2',
  ik: '#999999',
  ikTextbook: '#D55E00',
  noAlignNoSmooth: '#E69F00',
  alignOnly: '#009E73',
  oracle: '#CC79A7',
};

export const CONDITION_LABELS: Record<string, string> = {
  coolmoves: 'CoolMoves (full)',
  ik: 'fair IK (database proportions)',
  ikTextbook: 'IK, textbook proportions',
  noAlignNoSmooth: 'no alignment, no smoothing',
  alignOnly: 'alignment only',
  oracle: 'oracle: closest single DB pose (knows the truth)',
};

export function escapeXml(s: string): string {
  return s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');
}

/** A "nice" axis maximum and step for values up to `max` (1, 2, 2.5 or 5 × 10^k, about 5 ticks). */
export function niceAxis(max: number): { top: number; step: number } {
  if (!(max > 0) || !Number.isFinite(max)) return { top: 1, step: 0.2 };
  const raw = max / 5;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) ?? 10 * mag;
  return { top: Math.ceil(max / step - 1e-9) * step, step };
}

const n2 = (x: number) => Math.round(x * 100) / 100;

export function barChartSvg(c: BarChart): string {
  const W = c.width ?? 760, H = c.height ?? 440;
  const legendRows = Math.ceil(c.series.length / 2);
  const m = { left: 64, right: 20, top: c.subtitle ? 62 : 46, bottom: 56 + 20 * legendRows };
  const pw = W - m.left - m.right, ph = H - m.top - m.bottom;
  const finite = c.series.flatMap((s) => s.values).filter((v): v is number => v !== null && Number.isFinite(v));
  const { top, step } = niceAxis(Math.max(0, ...finite) * 1.08);
  const y = (v: number) => m.top + ph - (v / top) * ph;
  const dec = c.decimals ?? 1;
  const out: string[] = [];
  out.push(`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="Helvetica, Arial, sans-serif">`);
  out.push(`<rect width="${W}" height="${H}" fill="#ffffff"/>`);
  out.push(`<text x="${W / 2}" y="24" text-anchor="middle" font-size="17" font-weight="bold">${escapeXml(c.title)}</text>`);
  if (c.subtitle) out.push(`<text x="${W / 2}" y="44" text-anchor="middle" font-size="12" fill="#444">${escapeXml(c.subtitle)}</text>`);
  // Gridlines and y ticks.
  out.push('<g font-size="11" fill="#333">');
  for (let v = 0; v <= top + 1e-9; v += step) {
    const yy = n2(y(v));
    out.push(`<line x1="${m.left}" y1="${yy}" x2="${m.left + pw}" y2="${yy}" stroke="${v === 0 ? '#000' : '#ddd'}" stroke-width="1"/>`);
    out.push(`<text x="${m.left - 6}" y="${n2(yy + 4)}" text-anchor="end">${n2(v)}</text>`);
  }
  out.push('</g>');
  out.push(`<line x1="${m.left}" y1="${m.top}" x2="${m.left}" y2="${m.top + ph}" stroke="#000" stroke-width="1"/>`);
  out.push(`<text transform="translate(18 ${n2(m.top + ph / 2)}) rotate(-90)" text-anchor="middle" font-size="13">${escapeXml(c.yLabel)}</text>`);
  // Bars.
  const gw = pw / Math.max(1, c.groups.length);
  const inner = gw * 0.8, bw = inner / Math.max(1, c.series.length);
  c.groups.forEach((g, gi) => {
    const gx = m.left + gi * gw + (gw - inner) / 2;
    c.series.forEach((s, si) => {
      const v = s.values[gi];
      const x = n2(gx + si * bw + bw * 0.06), w = n2(bw * 0.88);
      if (v === null || v === undefined || !Number.isFinite(v)) {
        out.push(`<text x="${n2(x + w / 2)}" y="${n2(m.top + ph - 4)}" text-anchor="middle" font-size="9" fill="#888">n/a</text>`);
        return;
      }
      const yy = n2(y(Math.max(0, v)));
      out.push(`<rect x="${x}" y="${yy}" width="${w}" height="${n2(m.top + ph - yy)}" fill="${s.colour}"><title>${escapeXml(`${s.name}, ${g}: ${v.toFixed(dec)}`)}</title></rect>`);
      out.push(`<text x="${n2(x + w / 2)}" y="${n2(yy - 3)}" text-anchor="middle" font-size="${bw > 26 ? 10 : 8}" fill="#222">${v.toFixed(dec)}</text>`);
    });
    out.push(`<text x="${n2(m.left + gi * gw + gw / 2)}" y="${n2(m.top + ph + 18)}" text-anchor="middle" font-size="12">${escapeXml(g)}</text>`);
  });
  // Legend, two columns under the plot.
  const ly = m.top + ph + 38;
  c.series.forEach((s, i) => {
    const lx = m.left + (i % 2) * (pw / 2), yy = ly + Math.floor(i / 2) * 20;
    out.push(`<rect x="${n2(lx)}" y="${yy}" width="14" height="14" fill="${s.colour}"/>`);
    out.push(`<text x="${n2(lx + 20)}" y="${yy + 11}" font-size="12">${escapeXml(s.name)}</text>`);
  });
  out.push('</svg>');
  return out.join('\n') + '\n';
}
