// A floating text label: a CanvasTexture on a plane, redrawn only when its text changes.
import * as THREE from 'three';

export interface LabelOptions {
  widthM: number;
  heightM: number;
  px?: number; // canvas pixels per metre
  background?: string;
  color?: string;
  font?: number; // px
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
    const lines = text.split('\n');
    const font = this.opts.font ?? Math.floor(canvas.height / Math.max(2, lines.length + 1));
    ctx.font = `${font}px monospace`;
    ctx.fillStyle = color;
    ctx.textBaseline = 'top';
    ctx.textAlign = 'left';
    const lh = font * 1.25;
    let y = (canvas.height - lh * lines.length) / 2 + font * 0.1;
    for (const l of lines) { ctx.fillText(l, font * 0.6, y, canvas.width - font * 1.2); y += lh; }
    this.texture.needsUpdate = true;
  }
}
