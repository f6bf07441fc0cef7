// A floating text label: a CanvasTexture on a plane, redrawn only when its text changes.
import * as THREE from 'three';

export interface LabelOptions {
  widthM: number;
  heightM: number;
  px?: number; // canvas pixels per metre
  background?: string;
  color?: string;
  font?: number; // px
  /** Monospace (default) or sans-serif. */
  mono?: boolean;
}

export class CanvasLabel {
  readonly mesh: THREE.Mesh;
  private readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly texture: THREE.CanvasTexture;
  private text = '\u0000';
  private color: string;

  constructor(private readonly opts: LabelOptions) {
    const px = opts.px ?? 1000;
    this.canvas = document.createElement('canvas');
    this.canvas.width = Math.round(opts.widthM * px);
    this.canvas.height = Math.round(opts.heightM * px);
    this.ctx = this.canvas.getContext('2d')!;
    this.texture = new THREE.CanvasTexture(this.canvas);
    this.texture.colorSpace = THREE.SRGBColorSpace;
    this.color = opts.color ?? '#ffffff';
    this.mesh = new THREE.Mesh(
      new THREE.PlaneGeometry(opts.widthM, opts.heightM),
      new THREE.MeshBasicMaterial({ map: this.texture, transparent: true, toneMapped: false, depthWrite: false }),
    );
    this.mesh.renderOrder = 20;
  }

  /** Sets the text (lines separated by \n); redraws only if it changed. Empty text hides the label. */
  set(text: string, color = this.opts.color ?? '#ffffff'): void {
    if (text === this.text && color === this.color) return;
    this.text = text; this.color = color;
    this.mesh.visible = text.length > 0;
    if (!text) return;
    const { ctx, canvas } = this;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.fillStyle = this.opts.background ?? 'rgba(16, 20, 28, 0.82)';
    ctx.beginPath(); ctx.roundRect(0, 0, canvas.width, canvas.height, 16); ctx.fill();
    const font = this.opts.font ?? 32;
    ctx.font = `${font}px ${this.opts.mono === false ? 'sans-serif' : 'monospace'}`;
    const lines = wrapLines(ctx, text, canvas.width - font * 1.2);
    ctx.fillStyle = color;
    ctx.textBaseline = 'top';
    ctx.textAlign = 'left';
    const lh = font * 1.25;
    let y = Math.max(font * 0.3, (canvas.height - lh * lines.length) / 2 + font * 0.1);
    for (const l of lines) { if (y + lh > canvas.height + font * 0.2) break; ctx.fillText(l, font * 0.6, y); y += lh; }
    this.texture.needsUpdate = true;
  }
}

/** Splits on newlines, then wraps each line to `width` pixels at word boundaries. */
function wrapLines(ctx: CanvasRenderingContext2D, text: string, width: number): string[] {
  const out: string[] = [];
  for (const para of text.split('\n')) {
    let line = '';
    for (const word of para.split(' ')) {
      const t = line ? `${line} ${word}` : word;
      if (line && ctx.measureText(t).width > width) { out.push(line); line = word; } else line = t;
    }
    out.push(line);
  }
  return out;
}
