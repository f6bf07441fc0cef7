// The crowd-study clip (paper section 5): the CoolMoves (blue) and IK (white) skeletons side by side in a
// neutral room, a fixed third-person camera, optional "A"/"B" labels, rendered frame by frame from a
// recording's poses and encoded to WebM frame-exactly — WebCodecs' VideoEncoder makes the VP9 (or VP8)
// packets and mediabunny muxes them, each packet carrying the timestamp of its frame number, so the file
// holds exactly the frames asked for whatever the machine's speed. A canvas captured during an XR session
// is black; this re-renders from the recording instead, in the page or in headless Chromium (npm run video).
import * as THREE from 'three';
import { BufferTarget, EncodedPacket, EncodedVideoPacketSource, Output, WebMOutputFormat } from 'mediabunny';
import { J, POSE_FLOATS } from '../engine/skeleton.ts';
import { AVATAR_COLORS, SkeletalAvatar } from '../app/avatar.ts';

/** The poses of a clip, one per video frame (sampled by sampleClip). `coolmoves` null: not shown then. */
export interface ClipFrames {
  fps: number;
  count: number;
  /** count × POSE_FLOATS; a frame where CoolMoves was not shown holds NaN (drawn as absent). */
  coolmoves: Float32Array;
  ik: Float32Array;
}

export interface ClipOptions {
  width?: number;
  height?: number;
  /** Screen side of the CoolMoves skeleton (the IK one takes the other). */
  coolmovesSide?: 'left' | 'right';
  /** Labels drawn above the left and right skeletons, e.g. { left: 'A', right: 'B' }; none by default. */
  labels?: { left: string; right: string } | null;
  codec?: 'vp9' | 'vp8';
  bitrate?: number;
  /** Called after each frame is encoded (progress). */
  onFrame?: (i: number, count: number) => void;
}

const CODEC_STRING = { vp9: 'vp09.00.10.08', vp8: 'vp8' } as const;
/** Half the distance between the two skeletons, metres. */
const HALF_GAP = 0.5;

/** Each skeleton is centred on its mean hips over the clip (x, z), so walking stays in the fixed frame. */
function meanHips(poses: Float32Array, count: number): [number, number] {
  let x = 0, z = 0, n = 0;
  for (let i = 0; i < count; i++) {
    const o = i * POSE_FLOATS + 3 * J.hips;
    if (!Number.isFinite(poses[o])) continue;
    x += poses[o]; z += poses[o + 2]; n++;
  }
  return n ? [x / n, z / n] : [0, 0];
}

/** A scene with the two skeletons and the fixed camera; renders frame i into its canvas. */
export class ClipScene {
  readonly renderer: THREE.WebGLRenderer;
  readonly canvas: HTMLCanvasElement;
  /** What is encoded: the WebGL image with the labels drawn over it. */
  readonly output: HTMLCanvasElement;
  private readonly scene = new THREE.Scene();
  private readonly camera: THREE.PerspectiveCamera;
  private readonly cm = new SkeletalAvatar({ name: 'CoolMoves', color: AVATAR_COLORS.coolmoves });
  private readonly ik = new SkeletalAvatar({ name: 'IK', color: AVATAR_COLORS.ik });
  private readonly ctx2d: CanvasRenderingContext2D;
  private readonly pose = new Float32Array(POSE_FLOATS);

  constructor(readonly frames: ClipFrames, readonly opts: ClipOptions = {}) {
    const w = opts.width ?? 960, h = opts.height ?? 540;
    this.canvas = document.createElement('canvas');
    this.canvas.width = w; this.canvas.height = h;
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(w, h, false);
    this.output = document.createElement('canvas');
    this.output.width = w; this.output.height = h;
    this.ctx2d = this.output.getContext('2d')!;

    // Neutral room: a mid-grey backdrop and floor, so both the white and the blue skeleton read clearly.
    this.scene.background = new THREE.Color(0x59606b);
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(12, 12), new THREE.MeshStandardMaterial({ color: 0x6f7680, roughness: 1 }));
    floor.rotation.x = -Math.PI / 2;
    this.scene.add(floor);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 2.2));
    const key = new THREE.DirectionalLight(0xffffff, 1.4);
    key.position.set(1, 3, -2);
    this.scene.add(key);

    // The user faces −Z in the room (the mirror); the camera looks at them from the front, 3.6 m away.
    this.camera = new THREE.PerspectiveCamera(40, w / h, 0.1, 30);
    this.camera.position.set(0, 1.3, -3.6);
    this.camera.lookAt(0, 0.95, 0);
    this.camera.updateMatrixWorld();
    const right = new THREE.Vector3().setFromMatrixColumn(this.camera.matrixWorld, 0).setY(0).normalize();

    const cmSide = (opts.coolmovesSide ?? 'left') === 'left' ? -1 : 1;
    const place = (a: SkeletalAvatar, poses: Float32Array, side: number) => {
      const [x, z] = meanHips(poses, frames.count);
      a.offset.set(right.x * side * HALF_GAP - x, 0, right.z * side * HALF_GAP - z);
      this.scene.add(a.group);
    };
    place(this.cm, frames.coolmoves, cmSide);
    place(this.ik, frames.ik, -cmSide);
  }

  render(i: number): void {
    const f = this.frames;
    const at = i * POSE_FLOATS;
    this.pose.set(f.coolmoves.subarray(at, at + POSE_FLOATS));
    this.cm.visible = Number.isFinite(this.pose[0]) && this.cm.update(this.pose);
    this.ik.visible = this.ik.update(f.ik.subarray(at, at + POSE_FLOATS));
    this.renderer.render(this.scene, this.camera);
    const c = this.ctx2d, w = this.output.width, h = this.output.height;
    c.drawImage(this.canvas, 0, 0);
    const labels = this.opts.labels;
    if (labels) {
      c.font = `bold ${Math.round(h * 0.09)}px sans-serif`;
      c.textAlign = 'center'; c.textBaseline = 'top';
      c.fillStyle = '#ffffff'; c.strokeStyle = '#000000'; c.lineWidth = Math.max(2, h / 180);
      for (const [text, x] of [[labels.left, w * 0.3], [labels.right, w * 0.7]] as const) {
        c.strokeText(text, x, h * 0.04); c.fillText(text, x, h * 0.04);
      }
    }
  }

  dispose(): void { this.renderer.dispose(); }
}

/** Renders and encodes the clip; resolves with the WebM file's bytes. */
export async function renderClipWebm(frames: ClipFrames, opts: ClipOptions = {}): Promise<Uint8Array> {
  if (typeof VideoEncoder === 'undefined') throw new Error('this browser has no WebCodecs VideoEncoder (it needs a secure context: https or localhost)');
  if (frames.count < 1) throw new Error('the clip has no frames');
  const scene = new ClipScene(frames, opts);
  const w = scene.output.width, h = scene.output.height, fps = frames.fps;
  const codec = opts.codec ?? 'vp9';
  const config: VideoEncoderConfig = { codec: CODEC_STRING[codec], width: w, height: h, bitrate: opts.bitrate ?? 4_000_000, framerate: fps, latencyMode: 'quality' };
  const support = await VideoEncoder.isConfigSupported(config);
  if (!support.supported) throw new Error(`this browser's VideoEncoder cannot encode ${config.codec} at ${w}×${h}`);

  const output = new Output({ format: new WebMOutputFormat(), target: new BufferTarget() });
  const source = new EncodedVideoPacketSource(codec);
  output.addVideoTrack(source, { frameRate: fps });
  await output.start();

  // Packets go to the muxer in the encoder's (decode) order; each add() waits for the previous one.
  let chain: Promise<void> = Promise.resolve();
  let failure: Error | null = null;
  const encoder = new VideoEncoder({
    output: (chunk, meta) => { chain = chain.then(() => source.add(EncodedPacket.fromEncodedChunk(chunk), meta)); },
    error: (e) => { failure = e as Error; },
  });
  encoder.configure(config);
  const us = (k: number) => Math.round((k * 1_000_000) / fps);
  try {
    for (let i = 0; i < frames.count; i++) {
      scene.render(i);
      const frame = new VideoFrame(scene.output, { timestamp: us(i), duration: us(i + 1) - us(i) });
      encoder.encode(frame, { keyFrame: i % (2 * fps) === 0 });
      frame.close();
      // Back-pressure: let the encoder drain rather than queue the whole clip in memory.
      while (encoder.encodeQueueSize > 4) await new Promise((r) => setTimeout(r, 1));
      if (failure) throw failure;
      opts.onFrame?.(i, frames.count);
    }
    await encoder.flush();
    await chain;
    if (failure) throw failure;
    await output.finalize();
  } finally {
    if (encoder.state !== 'closed') encoder.close();
    scene.dispose();
  }
  return new Uint8Array((output.target as BufferTarget).buffer!);
}
