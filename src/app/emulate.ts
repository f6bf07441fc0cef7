// ?emulate=1: a Meta Quest 3 emulated by IWER, so "Enter VR" works on a desktop, plus a small
// keyboard/mouse driver for the emulated headset and controllers (IWER's own dev UI is a separate
// package). Loaded with a dynamic import, so IWER never ships in the normal page.
//
// Controls (shown on the page while emulating):
//   W A S D      walk (in the head's heading)          R / F   up / down
//   ← → ↑ ↓      turn / look up and down               right-drag   look around
//   mouse        the right controller's ray aims at the pointer
//   left click   right trigger (select)                 Q / E   left / right trigger
//   Shift+mouse  move the right controller in the view plane; Alt+mouse the left one; wheel: depth
//   J / K        left / right jab                       T / Y   toggle left / right tracking
//   Esc          leave VR
import { XRDevice, metaQuest3 } from 'iwer';

export function installEmulator(): XRDevice {
  const device = new XRDevice(metaQuest3, { stereoEnabled: true });
  // Chromium on a secure origin exposes a native navigator.xr with no hardware behind it: without
  // forceInstall IWER would step aside and every requestSession would fail.
  device.installRuntime({ forceInstall: true });
  return device;
}

type Side = 'left' | 'right';
interface V3 { x: number; y: number; z: number }

/** q · v for a unit quaternion (x, y, z, w). */
function rotate(q: { x: number; y: number; z: number; w: number }, v: V3, out: V3): V3 {
  const tx = 2 * (q.y * v.z - q.z * v.y), ty = 2 * (q.z * v.x - q.x * v.z), tz = 2 * (q.x * v.y - q.y * v.x);
  out.x = v.x + q.w * tx + (q.y * tz - q.z * ty);
  out.y = v.y + q.w * ty + (q.z * tx - q.x * tz);
  out.z = v.z + q.w * tz + (q.x * ty - q.y * tx);
  return out;
}

/** Quaternion turning −Z onto the unit direction d (yaw then pitch; no roll). */
function lookQuat(d: V3, out: { x: number; y: number; z: number; w: number }): void {
  const yaw = Math.atan2(-d.x, -d.z), pitch = Math.asin(Math.max(-1, Math.min(1, d.y)));
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2), cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  out.x = cy * sp; out.y = sy * cp; out.z = -sy * sp; out.w = cy * cp;
}

export class EmulatorDriver {
  private readonly keys = new Set<string>();
  private yaw = 0;
  private pitch = 0;
  private dragging = false;
  private lastX = 0;
  private lastY = 0;
  private mouse: { x: number; y: number } | null = null;
  private mouseMoved = false;
  private readonly jab: Record<Side, number> = { left: -1, right: -1 };
  private readonly tmp: V3 = { x: 0, y: 0, z: 0 };
  private readonly tmp2: V3 = { x: 0, y: 0, z: 0 };
  private readonly q = { x: 0, y: 0, z: 0, w: 1 };
  private readonly jabBase: Record<Side, V3> = { left: { x: 0, y: 0, z: 0 }, right: { x: 0, y: 0, z: 0 } };
  private readonly disposers: Array<() => void> = [];

  constructor(private readonly device: XRDevice, target: Window = window) {
    const on = <K extends keyof WindowEventMap>(type: K, fn: (e: WindowEventMap[K]) => void, opts?: AddEventListenerOptions): void => {
      target.addEventListener(type, fn as EventListener, opts);
      this.disposers.push(() => target.removeEventListener(type, fn as EventListener));
    };
    on('keydown', (e) => this.key(e, true));
    on('keyup', (e) => this.key(e, false));
    on('blur', () => this.keys.clear());
    on('contextmenu', (e) => { if (this.active) e.preventDefault(); });
    on('pointerdown', (e) => {
      if (!this.active) return;
      if (e.button === 2) { this.dragging = true; this.lastX = e.clientX; this.lastY = e.clientY; }
      if (e.button === 0) this.trigger('right', 1);
    });
    on('pointerup', (e) => {
      if (e.button === 2) this.dragging = false;
      if (e.button === 0 && this.active) this.trigger('right', 0);
    });
    on('pointermove', (e) => {
      if (!this.active) return;
      if (this.dragging) {
        this.yaw -= (e.clientX - this.lastX) * 0.005;
        this.pitch = Math.max(-1.4, Math.min(1.4, this.pitch - (e.clientY - this.lastY) * 0.005));
        this.lastX = e.clientX; this.lastY = e.clientY;
        this.applyHeadRotation();
        return;
      }
      if (e.shiftKey || e.altKey) this.moveInViewPlane(e.altKey ? 'left' : 'right', e.movementX, e.movementY);
      else { this.mouse = { x: e.clientX, y: e.clientY }; this.mouseMoved = true; }
    });
    on('wheel', (e) => {
      if (!this.active || !(e.shiftKey || e.altKey)) return;
      const c = this.device.controllers[e.altKey ? 'left' : 'right'];
      if (!c) return;
      rotate(this.device.quaternion, { x: 0, y: 0, z: Math.sign(e.deltaY) * 0.03 }, this.tmp);
      c.position.x += this.tmp.x; c.position.y += this.tmp.y; c.position.z += this.tmp.z;
    }, { passive: true });
  }

  get active(): boolean { return !!this.device.activeSession; }

  dispose(): void { for (const d of this.disposers) d(); }

  private key(e: KeyboardEvent, down: boolean): void {
    if (!this.active) return;
    const k = e.code;
    if (down && !e.repeat) {
      if (k === 'KeyQ') this.trigger('left', 1);
      if (k === 'KeyE') this.trigger('right', 1);
      if (k === 'KeyJ') this.startJab('left');
      if (k === 'KeyK') this.startJab('right');
      if (k === 'KeyT') this.toggleTracking('left');
      if (k === 'KeyY') this.toggleTracking('right');
      if (k === 'Escape') void this.device.activeSession?.end();
    }
    if (!down) {
      if (k === 'KeyQ') this.trigger('left', 0);
      if (k === 'KeyE') this.trigger('right', 0);
    }
    if (down) this.keys.add(k); else this.keys.delete(k);
  }

  private trigger(side: Side, v: number): void { this.device.controllers[side]?.updateButtonValue('trigger', v); }

  private toggleTracking(side: Side): void {
    const c = this.device.controllers[side];
    if (c) c.connected = !c.connected;
  }

  private startJab(side: Side): void {
    const c = this.device.controllers[side];
    if (!c || this.jab[side] >= 0) return;
    this.jabBase[side].x = c.position.x; this.jabBase[side].y = c.position.y; this.jabBase[side].z = c.position.z;
    this.jab[side] = 0;
  }

  private applyHeadRotation(): void {
    const cy = Math.cos(this.yaw / 2), sy = Math.sin(this.yaw / 2), cp = Math.cos(this.pitch / 2), sp = Math.sin(this.pitch / 2);
    // yaw about Y, then pitch about the new X
    this.device.quaternion.set(cy * sp, sy * cp, -sy * sp, cy * cp);
  }

  private moveInViewPlane(side: Side, dx: number, dy: number): void {
    const c = this.device.controllers[side];
    if (!c) return;
    rotate(this.device.quaternion, { x: dx * 0.002, y: -dy * 0.002, z: 0 }, this.tmp);
    c.position.x += this.tmp.x; c.position.y += this.tmp.y; c.position.z += this.tmp.z;
  }

  /** Call once per rendered frame. Only acts on the driver's own input (tests can drive IWER directly). */
  update(dt: number): void {
    if (!this.active || dt <= 0 || dt > 0.2) return;
    const d = this.device;
    // Walking and turning.
    let mx = 0, mz = 0, my = 0;
    if (this.keys.has('KeyW')) mz -= 1;
    if (this.keys.has('KeyS')) mz += 1;
    if (this.keys.has('KeyA')) mx -= 1;
    if (this.keys.has('KeyD')) mx += 1;
    if (this.keys.has('KeyR')) my += 1;
    if (this.keys.has('KeyF')) my -= 1;
    let turned = false;
    if (this.keys.has('ArrowLeft')) { this.yaw += 1.5 * dt; turned = true; }
    if (this.keys.has('ArrowRight')) { this.yaw -= 1.5 * dt; turned = true; }
    if (this.keys.has('ArrowUp')) { this.pitch = Math.min(1.4, this.pitch + dt); turned = true; }
    if (this.keys.has('ArrowDown')) { this.pitch = Math.max(-1.4, this.pitch - dt); turned = true; }
    if (turned) this.applyHeadRotation();
    if (mx || mz || my) {
      const s = 1.2 * dt, c = Math.cos(this.yaw), sn = Math.sin(this.yaw);
      const wx = (mx * c + mz * sn) * s, wz = (-mx * sn + mz * c) * s, wy = my * s;
      d.position.x += wx; d.position.y += wy; d.position.z += wz;
      for (const side of ['left', 'right'] as const) {
        const ctl = d.controllers[side];
        if (ctl) { ctl.position.x += wx; ctl.position.y += wy; ctl.position.z += wz; }
      }
    }
    // Aim the right controller's ray at the mouse pointer.
    if (this.mouseMoved && this.mouse) {
      this.mouseMoved = false;
      this.aimAt('right', this.mouse.x, this.mouse.y);
    }
    // Jabs: out 35 cm along the head's heading and back, 0.3 s.
    for (const side of ['left', 'right'] as const) {
      if (this.jab[side] < 0) continue;
      const ctl = d.controllers[side];
      if (!ctl) { this.jab[side] = -1; continue; }
      this.jab[side] += dt / 0.3;
      const t = Math.min(1, this.jab[side]);
      const reach = Math.sin(Math.PI * t) * 0.35;
      rotate(d.quaternion, { x: 0, y: 0, z: -reach }, this.tmp);
      const b = this.jabBase[side];
      ctl.position.set(b.x + this.tmp.x, b.y + this.tmp.y * 0.3, b.z + this.tmp.z);
      if (t >= 1) this.jab[side] = -1;
    }
  }

  /** Points a controller's −Z (its target ray) through the pixel (px, py) of the stereo canvas. */
  private aimAt(side: Side, px: number, py: number): void {
    const d = this.device, ctl = d.controllers[side];
    if (!ctl) return;
    const w = window.innerWidth, h = window.innerHeight;
    const stereo = d.stereoEnabled;
    const eyeW = stereo ? w / 2 : w;
    const inRight = stereo && px >= eyeW;
    const ex = ((inRight ? px - eyeW : px) / eyeW) * 2 - 1, ey = 1 - (py / h) * 2;
    const t = Math.tan(d.fovy / 2), aspect = eyeW / h;
    // Pointer ray in the head frame, then world; the target point 2 m along it.
    rotate(d.quaternion, { x: ex * t * aspect, y: ey * t, z: -1 }, this.tmp);
    const n = Math.hypot(this.tmp.x, this.tmp.y, this.tmp.z);
    const eyeOff = stereo ? (inRight ? 1 : -1) * d.ipd / 2 : 0;
    rotate(d.quaternion, { x: eyeOff, y: 0, z: 0 }, this.tmp2);
    const tx = d.position.x + this.tmp2.x + (this.tmp.x / n) * 2;
    const ty = d.position.y + this.tmp2.y + (this.tmp.y / n) * 2;
    const tz = d.position.z + this.tmp2.z + (this.tmp.z / n) * 2;
    const dx = tx - ctl.position.x, dy = ty - ctl.position.y, dz = tz - ctl.position.z;
    const m = Math.hypot(dx, dy, dz) || 1;
    lookQuat({ x: dx / m, y: dy / m, z: dz / m }, this.q);
    ctl.quaternion.set(this.q.x, this.q.y, this.q.z, this.q.w);
  }
}

export const EMULATOR_HELP = [
  'Emulated Quest 3 (IWER). In VR:',
  'WASD walk · R/F up/down · arrows turn · right-drag look',
  'mouse aims the right ray · click = trigger · Q/E triggers',
  'Shift/Alt+mouse move right/left controller · wheel depth',
  'J/K jab · T/Y toggle left/right tracking · Esc leave VR',
].join('\n');
