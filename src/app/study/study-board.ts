// The study's screens on the in-headset panel (Panel.setContent): large type, a visible block timer,
// big answer buttons for ray + trigger or pinch. It only draws what the study mode gives it; it never
// knows which condition is running, so it cannot show it.
import { HOVER_COLORS, PANEL_PIXELS, roundRect, wrap, type PanelContent, type PanelHand, type PanelItem } from '../panel.ts';

export interface BoardButton { id: string; label: string; enabled?: boolean; active?: boolean }

export interface BoardView {
  title: string;
  progress: string;
  body: string[];
  /** Seconds left in a timed step (shown big), or null. */
  timer: number | null;
  /** Questions with their answer buttons (one row each). */
  questions: Array<{ text: string; options: BoardButton[]; caption?: [string, string] }>;
  /** The step's actions (Start, Continue, Calibrate…), at the bottom. */
  actions: BoardButton[];
  note: string;
}

const M = 36;

export class StudyBoard implements PanelContent {
  view: BoardView = { title: '', progress: '', body: [], timer: null, questions: [], actions: [], note: '' };
  /** Where the last layout put each question's text (y, lines), for draw(). */
  private textRows: Array<{ y: number; lines: string[] }> = [];
  private bodyLines: string[] = [];
  private measure: CanvasRenderingContext2D | null = null;

  layout(): PanelItem[] {
    const v = this.view;
    const ctx = this.measure ??= document.createElement('canvas').getContext('2d')!;
    const W = PANEL_PIXELS.width - 2 * M;
    const items: PanelItem[] = [];
    ctx.font = '30px sans-serif';
    this.bodyLines = v.body.flatMap((p) => wrap(ctx, p, W));
    let y = 130 + this.bodyLines.length * 40 + (v.timer !== null ? 150 : 20);
    this.textRows = [];
    ctx.font = '30px sans-serif';
    for (const q of v.questions) {
      const lines = wrap(ctx, q.text, W);
      this.textRows.push({ y, lines });
      y += lines.length * 38 + 10;
      const n = q.options.length, gap = n > 2 ? 8 : 24, w = (W - gap * (n - 1)) / n, h = n > 2 ? 96 : 84;
      q.options.forEach((o, i) => items.push({ id: o.id, label: o.label, x: M + i * (w + gap), y, w, h, kind: 'button', active: !!o.active, enabled: o.enabled ?? true }));
      y += h + (q.caption ? 44 : 24);
    }
    const n = v.actions.length;
    if (n) {
      const gap = 20, w = (W - gap * (n - 1)) / n, h = 96, ay = Math.max(y + 20, PANEL_PIXELS.height - 90 - h);
      v.actions.forEach((a, i) => items.push({ id: a.id, label: a.label, x: M + i * (w + gap), y: ay, w, h, kind: 'button', active: !!a.active, enabled: a.enabled ?? true }));
    }
    return items;
  }

  draw(ctx: CanvasRenderingContext2D, items: PanelItem[], hover: Record<PanelHand, string | null>, size: { width: number; height: number }): void {
    const v = this.view;
    ctx.fillStyle = '#f4f5f7'; ctx.fillRect(0, 0, size.width, size.height);
    ctx.strokeStyle = '#9aa4b5'; ctx.lineWidth = 6; ctx.strokeRect(3, 3, size.width - 6, size.height - 6);
    ctx.textBaseline = 'middle'; ctx.textAlign = 'left';
    ctx.fillStyle = '#14171c'; ctx.font = 'bold 46px sans-serif';
    ctx.fillText(v.title, M, 60);
    ctx.font = '24px sans-serif'; ctx.fillStyle = '#5b6472'; ctx.textAlign = 'right';
    ctx.fillText(v.progress, size.width - M, 104);
    ctx.textAlign = 'left'; ctx.font = '30px sans-serif'; ctx.fillStyle = '#14171c';
    let y = 150;
    for (const l of this.bodyLines) { ctx.fillText(l, M, y); y += 40; }
    if (v.timer !== null) {
      const s = Math.ceil(v.timer);
      ctx.font = 'bold 110px monospace'; ctx.textAlign = 'center';
      ctx.fillStyle = s > 0 ? '#14171c' : '#1a7f37';
      ctx.fillText(`${Math.floor(s / 60)}:${String(s % 60).padStart(2, '0')}`, size.width / 2, y + 60);
      ctx.textAlign = 'left';
    }
    ctx.font = '30px sans-serif'; ctx.fillStyle = '#14171c';
    v.questions.forEach((q, qi) => {
      const row = this.textRows[qi];
      if (!row) return;
      row.lines.forEach((l, i) => ctx.fillText(l, M, row.y + 16 + i * 38));
      if (q.caption) {
        const opts = items.filter((it) => q.options.some((o) => o.id === it.id));
        const last = opts[opts.length - 1];
        if (last) {
          ctx.font = '22px sans-serif'; ctx.fillStyle = '#5b6472';
          ctx.fillText(q.caption[0], M, last.y + last.h + 22);
          ctx.textAlign = 'right'; ctx.fillText(q.caption[1], size.width - M, last.y + last.h + 22); ctx.textAlign = 'left';
          ctx.font = '30px sans-serif'; ctx.fillStyle = '#14171c';
        }
      }
    });
    for (const it of items) {
      ctx.fillStyle = !it.enabled ? '#d5d9e0' : it.active ? '#2f74ff' : '#2c3340';
      roundRect(ctx, it.x, it.y, it.w, it.h, 14); ctx.fill();
      ctx.fillStyle = !it.enabled ? '#8a919c' : '#ffffff';
      ctx.textAlign = 'center'; ctx.font = `bold ${it.h >= 90 ? 36 : 32}px sans-serif`;
      ctx.fillText(it.label, it.x + it.w / 2, it.y + it.h / 2 + 1);
      (Object.keys(hover) as PanelHand[]).filter((h) => hover[h] === it.id).forEach((h, k) => {
        ctx.strokeStyle = HOVER_COLORS[h]; ctx.lineWidth = 6;
        roundRect(ctx, it.x - 5 - 6 * k, it.y - 5 - 6 * k, it.w + 10 + 12 * k, it.h + 10 + 12 * k, 16); ctx.stroke();
      });
    }
    if (v.note) {
      ctx.textAlign = 'left'; ctx.font = '24px sans-serif'; ctx.fillStyle = '#8a4b00';
      wrap(ctx, v.note, size.width - 2 * M).slice(0, 2).forEach((l, i) => ctx.fillText(l, M, size.height - 56 + i * 28));
    }
  }
}
