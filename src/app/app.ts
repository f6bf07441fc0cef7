// The CoolMoves XR page: one three.js scene used three ways —
//   in a headset (WebXR immersive-vr, local-floor): the user is the avatar, first person, with the
//     mirror and the panel;
//   on a desktop: the same room seen by an orbit camera, the avatars replaying a held-out database clip;
//   as a spectator (?spectator=1): the avatars another tab of this browser is drawing, relayed.
// Per frame: input (XR poses → engine input frame, or the replay) → post to the Worker (never waits)
// → IK on this thread → the Worker's latest pose brought to this frame (arm re-solve) → draw.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { EngineClient, type EngineStatus } from '../worker/client.ts';
import { IkSolver, TPoseSpanDetector } from '../engine/ik/index.ts';
import { fetchMotionDatabase } from '../engine/motiondb.ts';
import { createInputFrame, IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS, IN_LEFT_TRACKED, IN_RIGHT_TRACKED, IN_TIME, type PoseSolver } from '../engine/types.ts';
import { J, POSE_FLOATS } from '../engine/skeleton.ts';
import { AVATAR_COLORS, SkeletalAvatar } from './avatar.ts';
import { ArmResolver } from './arm-resolve.ts';
import { BagSwing, buildBag, buildMirrorWall, buildRoomShell, Mirror } from './room.ts';
import { Panel, type PanelHand, type StatusLine } from './panel.ts';
import { CanvasLabel } from './label.ts';
import {
  chooseFrameRate, frameIsFinite, HandSource, heightFromEyes, RateMeter, writeHand, writeHead, type PoseLike,
} from './xr-input.ts';
import { ClipReplay, chooseReplayClip, writeIdleInput } from './demo.ts';
import { RelayReceiver, RelaySender, type RelayFrame } from './relay.ts';
import {
  attributionLine, DEFAULT_SETTINGS, defaultDatabase, needsAttribution, parseIndex, prettyName,
  type AvatarChoice, type DbEntry, type Settings,
} from './settings.ts';
import type { EmulatorDriver } from './emulate.ts';

export interface AppOptions {
  container: HTMLElement;
  /** ?spectator=1 */
  spectator: boolean;
  /** ?emulate=1: the emulator driver, installed before this app touched navigator.xr. */
  emulator: EmulatorDriver | null;
  /** ?fps=: preferred XR frame rate (used when the device offers it). */
  fps: number;
  /** ?db=: the database to start with. */
  db: string | null;
  /** ?aa=0 turns antialiasing off (software-rendered test browsers). */
  antialias: boolean;
  /** DOM elements of the page around the canvas. */
  dom: { enterVr: HTMLButtonElement | null; status: HTMLElement | null; debug: HTMLElement | null; licence: HTMLElement | null };
}

type Side = 'left' | 'right';
const SIDES: readonly Side[] = ['left', 'right'];
/** Where the IK avatar stands when both are shown: beside the CoolMoves one (the user's left). */
const IK_SIDE_OFFSET = new THREE.Vector3(-0.9, 0, 0);
/** A CoolMoves pose older than this is not shown (the Worker is stalled or gone). */
const STALE_MS = 500;
const RETRY_DELAYS_S = [2, 4, 8, 15, 30];
const PANEL_POSE = { x: 0.95, y: 1.22, z: -0.5 } as const;

// Per-frame scratch (module level, reused).
const _o = new THREE.Vector3();
const _d = new THREE.Vector3();
const _q = new THREE.Quaternion();
const _v = new THREE.Vector3();
const _ndc = new THREE.Vector2();
const _raycaster = new THREE.Raycaster();
const _minusZ = new THREE.Vector3(0, 0, -1);

interface ControllerView {
  group: THREE.Group;
  ray: THREE.Line;
  /** Ray pose this frame (world), valid when `hasRay`. */
  origin: THREE.Vector3;
  dir: THREE.Vector3;
  hasRay: boolean;
}

/** What the tests read (window.__coolmoves.state), updated in place. */
export interface LiveState {
  mode: 'desktop' | 'xr' | 'spectator';
  frames: number;
  xrFrames: number;
  ready: boolean;
  fps: number;
  targetFps: number | null;
  sessionFps: number | null;
  message: string;
  messages: string[];
  nonFinitePoses: number;
  replayClip: string | null;
  /** The replayed clip is left out of the engine's search (false for one-clip databases). */
  replayHeldOut: boolean;
  spectatorFrames: number;
}

export class App {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly orbit: OrbitControls;
  readonly mirror: Mirror;
  readonly panel: Panel;
  readonly cm = new SkeletalAvatar({ name: 'CoolMoves', color: AVATAR_COLORS.coolmoves });
  readonly ikAvatar = new SkeletalAvatar({ name: 'IK', color: AVATAR_COLORS.ik });
  readonly engine: EngineClient | null;
  readonly settings: Settings = { ...DEFAULT_SETTINGS };
  readonly state: LiveState = {
    mode: 'desktop', frames: 0, xrFrames: 0, ready: false, fps: 0, targetFps: null, sessionFps: null,
    message: '', messages: [], nonFinitePoses: 0, replayClip: null, replayHeldOut: false, spectatorFrames: 0,
  };
  databases: DbEntry[] = [];

  private readonly opts: AppOptions;
  private readonly ik: PoseSolver | null;
  private readonly input = createInputFrame();
  private readonly ikPose = new Float32Array(POSE_FLOATS);
  private readonly cmPose = new Float32Array(POSE_FLOATS);
  private readonly arms = new ArmResolver();
  private readonly rate = new RateMeter();
  private readonly bags: THREE.Object3D[] = [];
  private readonly bagSwing: BagSwing;
  private readonly controllers: Record<Side, ControllerView>;
  private readonly debugLabel = new CanvasLabel({ widthM: 0.5, heightM: 0.17, font: 22 });
  private readonly messageLabel = new CanvasLabel({ widthM: 0.9, heightM: 0.2, px: 800, font: 30, mono: false });
  private readonly relaySender: RelaySender | null;
  private readonly relay: RelayReceiver | null;
  private replay: ClipReplay | null = null;
  private replayHeldOut = false;
  private demoStart = performance.now();
  private lastFrameMs = 0;
  private lastPoseSeq = -1;
  private lastPoseAt = -Infinity;
  private cmVisible = false;
  private ikVisible = true;
  private eyeHeight = 1.6;
  private readonly tpose = new TPoseSpanDetector();
  private savedCamera = new THREE.Vector3();
  private savedTarget = new THREE.Vector3();
  private session: XRSession | null = null;
  private retry = { name: '', attempt: 0, timer: 0 as ReturnType<typeof setTimeout> | 0 };
  private loadToken = 0;
  private debugShownAt = 0;
  private prevHands = new Float64Array(6);
  private mouseDown: { x: number; y: number } | null = null;
  private labelFollowing = true;
  private readonly buildRelayFrame = (): RelayFrame => this.relayFrame();
  private readonly handSource: Record<Side, XRInputSource | null> = { left: null, right: null };
  private readonly realPoseSeen: Record<Side, boolean> = { left: false, right: false };

  constructor(opts: AppOptions) {
    this.opts = opts;
    this.state.mode = opts.spectator ? 'spectator' : 'desktop';

    const r = this.renderer = new THREE.WebGLRenderer({ antialias: opts.antialias, powerPreference: 'high-performance' });
    r.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    r.setSize(opts.container.clientWidth || window.innerWidth, opts.container.clientHeight || window.innerHeight);
    r.xr.enabled = !opts.spectator;
    r.xr.setReferenceSpaceType('local-floor');
    opts.container.appendChild(r.domElement);

    this.scene.background = new THREE.Color(0x1d2129);
    this.camera = new THREE.PerspectiveCamera(60, window.innerWidth / window.innerHeight, 0.05, 60);
    this.camera.position.set(0.45, 1.9, 2.5);
    this.orbit = new OrbitControls(this.camera, r.domElement);
    this.orbit.target.set(-0.1, 1.1, -0.8);
    this.orbit.maxDistance = 4.5; this.orbit.minDistance = 0.6;
    this.orbit.maxPolarAngle = Math.PI * 0.55;
    this.orbit.enableDamping = true;
    this.orbit.update();

    // Lights: a hemisphere (the same for the room and its reflection) and a key light from above and behind.
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x5a4a3a, 2.0));
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(0.6, 3, 2);
    this.scene.add(key);

    // Room, mirror and bag; the mirror world gets the reflected copies.
    this.scene.add(buildRoomShell(), buildMirrorWall());
    this.mirror = new Mirror(this.scene);
    this.mirror.reflected.add(buildRoomShell());
    const bag = buildBag(), bagReflected = buildBag();
    this.scene.add(bag); this.mirror.reflected.add(bagReflected);
    this.bags.push(bag, bagReflected);
    this.bagSwing = new BagSwing(this.bags);

    // Avatars, each drawn twice: directly and in the mirror.
    this.scene.add(this.cm.group, this.ikAvatar.group);
    this.mirror.reflected.add(this.cm.mirrorGroup, this.ikAvatar.mirrorGroup);
    this.cm.visible = false;

    // Panel, labels.
    this.panel = new Panel(0.5);
    this.panel.mesh.position.set(PANEL_POSE.x, PANEL_POSE.y, PANEL_POSE.z);
    this.panel.mesh.rotation.y = Math.atan2(-PANEL_POSE.x, -PANEL_POSE.z);
    this.scene.add(this.panel.mesh);
    this.debugLabel.mesh.position.set(0, this.panel.heightM / 2 + 0.11, 0);
    this.panel.mesh.add(this.debugLabel.mesh);
    this.debugLabel.set('');
    this.messageLabel.mesh.position.set(0, 2.0, -1.6);
    this.scene.add(this.messageLabel.mesh);
    this.messageLabel.set('');

    this.controllers = { left: this.makeController(0x4fd6ff), right: this.makeController(0xffd54f) };

    if (opts.spectator) {
      this.engine = null; this.ik = null; this.relaySender = null;
      this.relay = new RelayReceiver();
      this.panel.mesh.visible = false;
      this.setMessage('Spectator: waiting for a CoolMoves tab of this browser to broadcast…', 'info');
    } else {
      this.engine = new EngineClient();
      this.ik = new IkSolver();
      this.relaySender = new RelaySender();
      this.relay = null;
      this.engine.on('status', (s) => this.onEngineStatus(s));
      this.engine.on('error', (s) => this.onEngineError(s));
      this.applyBody();
    }

    this.installDomHandlers();
    this.applySettings();
    r.setAnimationLoop((t, frame) => this.tick(t, frame));
  }

  // ---- start-up ----

  async start(): Promise<void> {
    if (this.opts.spectator) { this.state.ready = true; return; }
    this.setupEnterVr();
    try {
      const res = await fetch(`${import.meta.env.BASE_URL}motiondb/index.json`);
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      this.databases = parseIndex(await res.json()).databases;
    } catch (e) {
      this.databases = [];
      this.setMessage(`No database list (motiondb/index.json: ${(e as Error).message}); showing the IK avatar only.`, 'error');
    }
    const first = defaultDatabase({ version: 1, databases: this.databases }, this.opts.db);
    this.panelDirty();
    this.state.ready = true;
    if (first) this.selectDatabase(first);
  }

  private setupEnterVr(): void {
    const btn = this.opts.dom.enterVr;
    if (!btn) return;
    const xr = navigator.xr;
    if (!xr) {
      btn.disabled = true;
      btn.textContent = window.isSecureContext ? 'WebXR not available' : 'VR needs HTTPS (npm run serve:quest)';
      return;
    }
    xr.isSessionSupported('immersive-vr').then((ok) => {
      btn.disabled = !ok;
      btn.textContent = ok ? 'Enter VR' : 'VR not supported here';
    }).catch(() => { btn.disabled = true; btn.textContent = 'VR not supported here'; });
    btn.addEventListener('click', () => {
      if (this.session) { void this.session.end(); return; }
      void this.enterVr();
    });
  }

  async enterVr(): Promise<void> {
    const xr = navigator.xr;
    if (!xr || this.session) return;
    try {
      const session = await xr.requestSession('immersive-vr', {
        requiredFeatures: ['local-floor'], optionalFeatures: ['hand-tracking'],
      });
      await this.onSessionStart(session);
    } catch (e) {
      this.setMessage(`Could not enter VR: ${(e as Error).message}`, 'error');
    }
  }

  private async onSessionStart(session: XRSession): Promise<void> {
    this.session = session;
    this.savedCamera.copy(this.camera.position); this.savedTarget.copy(this.orbit.target);
    this.orbit.enabled = false;
    await this.renderer.xr.setSession(session);
    this.state.mode = 'xr';
    this.rate.reset();
    this.arms.reset();
    this.ik?.reset();
    this.engine?.reset();
    // In the headset the user is the input: no replay, and the engine searches the whole database.
    if (this.replay) { this.replay = null; this.engine?.exclude(null); }
    this.state.replayClip = null; this.state.replayHeldOut = false; this.replayHeldOut = false;
    session.addEventListener('select', (e) => this.onSelect(e as XRInputSourceEvent));
    session.addEventListener('end', () => this.onSessionEnd());
    session.addEventListener('frameratechange', () => { this.state.sessionFps = session.frameRate ?? null; this.panelDirty(); });
    if (this.opts.dom.enterVr) this.opts.dom.enterVr.textContent = 'Exit VR';
    // Ask for the rate that suits the device; the engine resamples whatever we get, and the overlay shows it.
    const rate = chooseFrameRate(session.supportedFrameRates, this.opts.fps);
    this.state.targetFps = rate;
    this.state.sessionFps = session.frameRate ?? null;
    if (rate !== null && typeof session.updateTargetFrameRate === 'function') {
      session.updateTargetFrameRate(rate).then(() => { this.state.sessionFps = session.frameRate ?? rate; })
        .catch((e) => this.setMessage(`Frame rate ${rate} Hz refused: ${(e as Error).message}`, 'warn'));
    }
    this.applySettings();
  }

  private onSessionEnd(): void {
    this.session = null;
    this.state.mode = 'desktop';
    this.orbit.enabled = true;
    this.camera.position.copy(this.savedCamera); this.orbit.target.copy(this.savedTarget);
    this.camera.quaternion.identity();
    this.orbit.update();
    this.messageLabel.mesh.position.set(0, 2.0, -1.6);
    this.messageLabel.mesh.rotation.set(0, 0, 0);
    for (const s of SIDES) { this.controllers[s].group.visible = false; this.panel.setHover(s, null); }
    if (this.opts.dom.enterVr) this.opts.dom.enterVr.textContent = 'Enter VR';
    this.rate.reset();
    this.demoStart = performance.now();
    this.ik?.reset(); this.engine?.reset(); this.arms.reset();
    this.applySettings();
    // Back on the desktop: replay a clip of the current database again.
    if (this.settings.database) this.selectDatabase(this.settings.database);
  }

  // ---- databases and the engine ----

  selectDatabase(name: string): void {
    const entry = this.databases.find((d) => d.name === name);
    const engine = this.engine;
    if (!entry || !engine) return;
    this.settings.database = name;
    if (entry.kind === 'style') { this.settings.family = entry.activity; if (entry.style) this.settings.style = entry.style; }
    if (this.retry.timer) clearTimeout(this.retry.timer);
    if (this.retry.name !== name) this.retry = { name, attempt: 0, timer: 0 };
    this.retry.timer = 0;
    const url = new URL(`${import.meta.env.BASE_URL}motiondb/${entry.file}`, location.href).href;
    const token = ++this.loadToken;
    this.applySettings();
    this.setMessage(`Loading ${prettyName(entry)}…`, 'info');

    const loadEngine = (): void => {
      engine.load(url).then((r) => {
        if (token !== this.loadToken) return;
        this.retry.attempt = 0;
        this.setMessage('', 'ok');
        this.note(`loaded ${r.name}: ${r.windows} windows in ${r.loadMs.toFixed(0)} ms`);
        this.panelDirty();
      }).catch((e: Error & { code?: string }) => {
        if (token !== this.loadToken || e.code === 'superseded') return;
        const delay = RETRY_DELAYS_S[Math.min(this.retry.attempt, RETRY_DELAYS_S.length - 1)];
        this.retry.attempt++;
        this.setMessage(`${prettyName(entry)} did not load (${e.code ?? 'error'}): ${e.message}. IK avatar only; retrying in ${delay} s.`, 'error');
        this.retry.timer = setTimeout(() => { if (token === this.loadToken) this.selectDatabase(name); }, delay * 1000);
      });
    };

    if (this.session) {
      // In the headset the user is the input: search the whole database.
      this.replay = null;
      this.state.replayClip = null; this.state.replayHeldOut = false; this.replayHeldOut = false;
      engine.exclude(null);
      loadEngine();
      return;
    }
    // On the desktop a held-out clip of the same database is the input; the engine leaves it out.
    fetchMotionDatabase(url).then(({ db }) => {
      if (token !== this.loadToken) return;
      const { clip, heldOut, from, to } = chooseReplayClip(db);
      this.replay = new ClipReplay(db, clip, undefined, { from, to });
      this.replayHeldOut = heldOut;
      this.state.replayHeldOut = heldOut;
      this.state.replayClip = this.replay.clip.name;
      this.demoStart = performance.now();
      engine.exclude(heldOut ? clip : null, { from, to });
      this.ik?.reset(); this.arms.reset();
      loadEngine();
    }).catch(() => {
      if (token !== this.loadToken) return;
      this.replay = null;
      this.state.replayClip = null;
      this.state.replayHeldOut = false;
      engine.exclude(null);
      loadEngine(); // the engine reports the failure in its own words
    });
  }

  private onEngineStatus(s: EngineStatus): void {
    // A restarted Worker reloads its database by itself; once it is back, the crash message goes.
    if (s.state === 'ready' && this.state.message.startsWith('Engine worker')) {
      this.note(`engine worker back: ${s.database} (restart ${s.restarts})`);
      this.setMessage('', 'ok');
    }
    this.panelDirty();
  }

  private onEngineError(s: EngineStatus): void {
    const code = s.error?.code ?? 'error';
    if (code === 'worker-crashed' || code === 'worker-stalled') {
      this.setMessage(`Engine worker ${code === 'worker-crashed' ? 'crashed' : 'stopped answering'}; restarting it. IK avatar meanwhile.`, 'error');
    }
    this.panelDirty();
  }

  /** The second half of the calibration: the arm span, once the user holds a T-pose (or a timeout). */
  private watchTPose(): void {
    const d = this.tpose;
    if (d.state === 'idle') return;
    d.push(this.input);
    if (d.state === 'done') {
      this.settings.armSpan = d.armSpan;
      this.applyBody();
      this.note(`calibrated arm span ${d.armSpan.toFixed(2)} m`);
      this.panelDirty();
    } else if (d.state === 'timeout') {
      this.note(`arm span not measured: no T-pose held within ${d.timeoutSeconds} s (press Calibrate to try again)`);
    } else return;
    d.state = 'idle';
  }

  private applyBody(): void {
    const body = { height: this.settings.height, armSpan: this.settings.armSpan };
    this.ik?.setBody(body);
    this.engine?.setBody(body);
  }

  private applySettings(): void {
    const s = this.settings;
    this.mirror.enabled = s.mirror;
    this.cm.showLegs = s.legs; this.ikAvatar.showLegs = s.legs;
    const entry = this.databases.find((d) => d.name === s.database);
    const boxing = !entry || entry.activity === 'boxing';
    for (const b of this.bags) b.visible = boxing;
    this.engine?.setParams({ strength: s.strength });
    if (this.opts.dom.debug) this.opts.dom.debug.hidden = !s.debug || this.state.mode === 'xr';
    this.debugLabel.mesh.visible = s.debug;
    if (!s.debug) this.debugLabel.set('');
    const lic = this.opts.dom.licence;
    if (lic) lic.textContent = entry && needsAttribution(entry) ? attributionLine(entry) : '';
    this.panelDirty();
  }

  private panelDirty(): void {
    this.panel.setView({ settings: this.settings, databases: this.databases, status: this.statusLines() });
    const st = this.opts.dom.status;
    if (st) st.textContent = this.statusLines().map((l) => l.text).join(' · ');
  }

  private statusLines(): StatusLine[] {
    const out: StatusLine[] = [];
    if (this.opts.spectator) { out.push({ text: this.state.message || 'spectating', tone: 'info' }); return out; }
    const s = this.engine?.status;
    if (s) {
      const db = s.database ?? '—';
      if (s.state === 'ready') out.push({ text: `Engine ready: ${db} (${s.windows} windows${s.restarts ? `, restarted ${s.restarts}×` : ''})`, tone: 'ok' });
      else if (s.state === 'loading') out.push({ text: `Engine loading${this.settings.database ? ` ${this.settings.database}` : ''}…`, tone: 'info' });
      else if (s.state === 'error') out.push({ text: `Engine error: ${s.error?.code ?? ''}`, tone: 'error' });
      else out.push({ text: 'Engine idle', tone: 'info' });
    }
    if (this.state.message) out.push({ text: this.state.message, tone: this.messageTone });
    return out;
  }

  private messageTone: StatusLine['tone'] = 'info';

  /** The one message the user should see now (panel + floating label); '' clears it. */
  private setMessage(text: string, tone: StatusLine['tone']): void {
    if (text === this.state.message && tone === this.messageTone) return;
    this.state.message = text;
    this.messageTone = tone;
    if (text) this.note(text);
    this.messageLabel.set(text && tone !== 'ok' ? text : '', tone === 'error' ? '#ff8a8a' : tone === 'warn' ? '#ffd27a' : '#e8e8e8');
    this.panelDirty();
  }

  private note(text: string): void {
    this.state.messages.push(text);
    if (this.state.messages.length > 50) this.state.messages.shift();
  }

  // ---- the panel ----

  private activate(id: string, u: number): void {
    const s = this.settings;
    if (id.startsWith('db:')) { this.selectDatabase(id.slice(3)); return; }
    if (id.startsWith('family:')) {
      s.family = id.slice(7);
      const styles = this.databases.filter((d) => d.kind === 'style' && d.activity === s.family);
      const pick = styles.find((d) => d.style === s.style) ?? styles[0];
      if (pick) this.selectDatabase(pick.name);
      return;
    } else if (id.startsWith('avatars:')) s.avatars = id.slice(8) as AvatarChoice;
    else if (id === 'toggle:legs') s.legs = !s.legs;
    else if (id === 'toggle:mirror') s.mirror = !s.mirror;
    else if (id === 'toggle:debug') s.debug = !s.debug;
    else if (id === 'slider:strength') s.strength = Math.round(Math.min(1, Math.max(0, (u - 0.02) / 0.96)) * 20) / 20;
    else if (id === 'calibrate') {
      s.height = Math.min(2.3, Math.max(1.0, heightFromEyes(this.eyeHeight)));
      this.applyBody();
      // The arms can't be out while aiming at the button: the press arms the T-pose detector.
      this.tpose.start(this.input[IN_TIME], s.height);
      this.note(`calibrated height ${s.height.toFixed(2)} m; now hold a T-pose (arms out, level) to measure the arm span`);
    } else return;
    this.applySettings();
  }

  private onSelect(e: XRInputSourceEvent): void {
    const ref = this.renderer.xr.getReferenceSpace();
    if (!ref) return;
    const pose = e.frame.getPose(e.inputSource.targetRaySpace, ref);
    if (!pose) return;
    rayFromPose(pose, _o, _d);
    const hit = this.panel.hit(_o, _d);
    if (hit && hit.item.id) this.activate(hit.item.id, hit.u);
  }

  private installDomHandlers(): void {
    const el = this.renderer.domElement;
    window.addEventListener('resize', () => this.onResize());
    window.addEventListener('keydown', (e) => {
      if (e.code === 'Backquote' || e.code === 'F3') { e.preventDefault(); this.activate('toggle:debug', 0); }
    });
    el.addEventListener('pointerdown', (e) => { this.mouseDown = { x: e.clientX, y: e.clientY }; });
    el.addEventListener('pointermove', (e) => {
      if (this.session) return;
      const hit = this.mouseHit(e.clientX, e.clientY);
      this.panel.setHover('mouse', hit?.item.id || null);
      el.style.cursor = hit?.item.id ? 'pointer' : '';
    });
    el.addEventListener('pointerup', (e) => {
      const d = this.mouseDown; this.mouseDown = null;
      if (this.session || !d || Math.hypot(e.clientX - d.x, e.clientY - d.y) > 5) return;
      const hit = this.mouseHit(e.clientX, e.clientY);
      if (hit?.item.id) this.activate(hit.item.id, hit.u);
    });
  }

  private mouseHit(x: number, y: number) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    _ndc.set(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    _raycaster.setFromCamera(_ndc, this.camera);
    return this.panel.hit(_raycaster.ray.origin, _raycaster.ray.direction);
  }

  private onResize(): void {
    if (this.renderer.xr.isPresenting) return;
    const w = this.opts.container.clientWidth || window.innerWidth, h = this.opts.container.clientHeight || window.innerHeight;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.renderer.setSize(w, h);
  }

  private makeController(color: number): ControllerView {
    const group = new THREE.Group();
    const body = new THREE.Mesh(new THREE.BoxGeometry(0.03, 0.025, 0.07), new THREE.MeshLambertMaterial({ color: 0x4a4f5a }));
    body.position.z = 0.035;
    const tip = new THREE.Mesh(new THREE.SphereGeometry(0.012, 10, 8), new THREE.MeshBasicMaterial({ color }));
    const geo = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, -1)]);
    const ray = new THREE.Line(geo, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.8 }));
    ray.scale.z = 0.6;
    group.add(body, tip, ray);
    group.visible = false;
    group.matrixAutoUpdate = false;
    this.scene.add(group);
    return { group, ray, origin: new THREE.Vector3(), dir: new THREE.Vector3(0, 0, -1), hasRay: false };
  }

  // ---- the frame ----

  private tick(timeMs: number, frame?: XRFrame): void {
    const now = performance.now();
    const dt = this.lastFrameMs > 0 ? (now - this.lastFrameMs) / 1000 : 0;
    this.lastFrameMs = now;
    this.state.frames++;
    this.opts.emulator?.update(dt);

    if (this.opts.spectator) this.spectatorFrame();
    else {
      let haveInput: boolean;
      if (frame && this.session) haveInput = this.xrFrame(frame, timeMs);
      else haveInput = this.desktopFrame(timeMs, now);
      if (haveInput) this.solveAndShow(now, dt);
      this.relaySender?.maybeSend(now, this.buildRelayFrame);
    }

    if (!frame) this.orbit.update();
    if (this.state.mode !== 'xr') this.rate.tick(timeMs);
    this.state.fps = this.rate.hz;
    this.bagSwing.step(dt);
    this.panel.refresh();
    if (this.settings.debug && now - this.debugShownAt > 250) { this.debugShownAt = now; this.showDebug(); }
    this.renderer.render(this.scene, this.camera);
  }

  /** Reads this XR frame's poses into the input frame. False if the viewer pose is missing. */
  private xrFrame(frame: XRFrame, timeMs: number): boolean {
    const ref = this.renderer.xr.getReferenceSpace();
    if (!ref) return false;
    this.state.xrFrames++;
    const tMs = frame.predictedDisplayTime ?? timeMs;
    this.rate.tick(tMs);
    const viewer = frame.getViewerPose(ref);
    if (!viewer) return false;
    writeHead(this.input, tMs / 1000, viewer);
    this.eyeHeight = viewer.transform.position.y;
    this.followHead(viewer.transform);

    for (const side of SIDES) {
      const view = this.controllers[side];
      let source: XRInputSource | null = null;
      const sources = frame.session.inputSources;
      for (let i = 0; i < sources.length; i++) if (sources[i].handedness === side) { source = sources[i]; break; }
      if (!source) {
        writeHand(this.input, side, null, HandSource.None);
        view.group.visible = false; view.hasRay = false; this.panel.setHover(side, null);
        continue;
      }
      // The wrist: a tracked hand's wrist joint, else the grip, else the target ray.
      const wrist = source.hand?.get('wrist');
      let pose: PoseLike | null | undefined, kind: HandSource;
      if (source.hand && wrist && frame.getJointPose) { pose = frame.getJointPose(wrist, ref) as PoseLike | undefined; kind = HandSource.Joint; }
      else if (source.gripSpace) { pose = frame.getPose(source.gripSpace, ref); kind = HandSource.Grip; }
      else { pose = frame.getPose(source.targetRaySpace, ref); kind = HandSource.TargetRay; }
      // An emulated (IMU-only) position means "lost" only for a source that has shown it can do better.
      if (this.handSource[side] !== source) { this.handSource[side] = source; this.realPoseSeen[side] = false; }
      if (pose && !pose.emulatedPosition) this.realPoseSeen[side] = true;
      writeHand(this.input, side, pose, kind, this.realPoseSeen[side]);
      // The pointer ray.
      const rayPose = frame.getPose(source.targetRaySpace, ref);
      if (!rayPose) { view.group.visible = false; view.hasRay = false; this.panel.setHover(side, null); continue; }
      view.group.matrix.fromArray(rayPose.transform.matrix);
      view.group.matrixWorldNeedsUpdate = true;
      view.group.visible = true;
      rayFromPose(rayPose, view.origin, view.dir);
      view.hasRay = true;
      const hit = this.panel.hit(view.origin, view.dir);
      this.panel.setHover(side, hit?.item.id || null);
      view.ray.scale.z = hit ? hit.distance : 0.6;
      (view.ray.material as THREE.LineBasicMaterial).opacity = hit ? 1 : 0.5;
    }
    return true;
  }

  /**
   * The message label floats 1.3 m ahead of the head (heading only, a little above the eyes) and
   * follows lazily, so an error is seen wherever the user looks without being glued to the view.
   */
  private followHead(t: XRRigidTransform): void {
    const m = this.messageLabel.mesh;
    if (!m.visible) return;
    const q = t.orientation;
    // heading of the head's −Z, projected on the floor
    const fx = -2 * (q.x * q.z + q.w * q.y), fz = -(1 - 2 * (q.x * q.x + q.y * q.y));
    const n = Math.hypot(fx, fz) || 1;
    _v.set(t.position.x + (fx / n) * 1.3, t.position.y + 0.28, t.position.z + (fz / n) * 1.3);
    const d = m.position.distanceTo(_v);
    if (d > 0.6) this.labelFollowing = true; else if (d < 0.03) this.labelFollowing = false;
    if (this.labelFollowing) m.position.lerp(_v, 0.08);
    m.lookAt(t.position.x, t.position.y + 0.28, t.position.z);
  }

  private desktopFrame(timeMs: number, now: number): boolean {
    const t = (now - this.demoStart) / 1000;
    if (this.replay) this.replay.write(this.input, t);
    else writeIdleInput(this.input, t, this.settings.height);
    void timeMs;
    this.eyeHeight = this.input[IN_HEAD_POS + 1] + 0.1;
    return true;
  }

  private solveAndShow(now: number, dt: number): void {
    const input = this.input;
    if (!frameIsFinite(input)) { this.state.nonFinitePoses++; return; }
    this.watchTPose();
    const engine = this.engine!;
    engine.post(input, now);
    this.arms.remember(input);
    this.ik!.solve(input, this.ikPose);

    // Is there a fresh CoolMoves pose?
    const latest = engine.latest;
    if (latest && latest.seq !== this.lastPoseSeq) { this.lastPoseSeq = latest.seq; this.lastPoseAt = now; }
    const fresh = !!latest && engine.status.state === 'ready' && now - this.lastPoseAt < STALE_MS;
    const choice = this.settings.avatars;
    this.cmVisible = fresh && choice !== 'ik';
    this.ikVisible = choice !== 'coolmoves' || !this.cmVisible;
    const both = this.cmVisible && this.ikVisible;
    const inXr = this.state.mode === 'xr';
    this.ikAvatar.offset.copy(both ? IK_SIDE_OFFSET : _v.set(0, 0, 0));
    this.ikAvatar.firstPerson = inXr && !both;
    this.cm.firstPerson = inXr;

    if (this.ikVisible) { if (!this.ikAvatar.update(this.ikPose)) this.state.nonFinitePoses++; }
    if (this.cmVisible && latest) {
      this.arms.apply(latest.pose, input, this.cmPose, latest.inputTime);
      if (!this.cm.update(this.cmPose)) this.state.nonFinitePoses++;
    }
    this.cm.visible = this.cmVisible;
    this.ikAvatar.visible = this.ikVisible;

    // Punching the bag (the shown avatar's hands).
    const hands = this.cmVisible ? this.cm.shown : this.ikPose;
    if (this.bags[0].visible && dt > 0) {
      for (let k = 0; k < 2; k++) {
        const j = 3 * (k === 0 ? J.leftHand : J.rightHand);
        const vx = (hands[j] - this.prevHands[3 * k]) / dt, vz = (hands[j + 2] - this.prevHands[3 * k + 2]) / dt;
        this.bagSwing.hit(hands[j], hands[j + 1], hands[j + 2], vx, vz);
        this.prevHands[3 * k] = hands[j]; this.prevHands[3 * k + 1] = hands[j + 1]; this.prevHands[3 * k + 2] = hands[j + 2];
      }
    }
  }

  private spectatorFrame(): void {
    const relay = this.relay!;
    const f = relay.latest;
    this.state.spectatorFrames = relay.frames;
    if (!f || !relay.live) {
      this.setMessage(f ? 'Spectator: the broadcasting tab went quiet.' : 'Spectator: waiting for a CoolMoves tab of this browser (XR session or desktop demo)…', 'info');
      return;
    }
    this.setMessage('', 'ok');
    this.mirror.enabled = f.mirror;
    this.cm.showLegs = f.legs; this.ikAvatar.showLegs = f.legs;
    this.cmVisible = !!f.coolmoves;
    this.cm.visible = this.cmVisible;
    if (f.coolmoves) this.cm.update(f.coolmoves);
    this.ikVisible = f.avatars !== 'coolmoves' || !f.coolmoves;
    this.ikAvatar.visible = this.ikVisible;
    this.ikAvatar.offset.set(f.ikOffset[0], f.ikOffset[1], f.ikOffset[2]);
    this.ikAvatar.update(f.ik);
    // Follow the avatar with the orbit target.
    const src = f.coolmoves ?? f.ik;
    _v.set(src[3 * J.hips], src[3 * J.hips + 1] + 0.1, src[3 * J.hips + 2]);
    this.orbit.target.lerp(_v, 0.05);
    for (const side of SIDES) {
      const p = side === 'left' ? f.left : f.right, view = this.controllers[side];
      view.group.visible = !!p;
      if (p) { view.group.matrix.compose(_v.set(p[0], p[1], p[2]), _q.set(p[3], p[4], p[5], p[6]), _o.set(1, 1, 1)); view.group.matrixWorldNeedsUpdate = true; }
    }
  }

  private relayFrame(): RelayFrame {
    const inp = this.input;
    const hand = (side: Side): number[] | null => {
      const v = this.controllers[side];
      if (this.state.mode === 'xr') {
        if (!v.group.visible) return null;
        v.group.matrix.decompose(_o, _q, _v);
        return [_o.x, _o.y, _o.z, _q.x, _q.y, _q.z, _q.w];
      }
      const at = side === 'left' ? IN_LEFT_POS : IN_RIGHT_POS;
      if (inp[side === 'left' ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED] === 0) return null;
      return [inp[at], inp[at + 1], inp[at + 2], 0, 0, 0, 1];
    };
    return {
      type: 'frame', source: this.state.mode === 'xr' ? 'xr' : 'demo', sentAt: performance.now(),
      coolmoves: this.cmVisible ? this.cm.shown.slice() : null,
      ik: this.ikPose.slice(),
      ikOffset: [this.ikAvatar.offset.x, this.ikAvatar.offset.y, this.ikAvatar.offset.z],
      head: Array.from(inp.subarray(IN_HEAD_POS, IN_HEAD_POS + 7)),
      left: hand('left'), right: hand('right'),
      avatars: this.settings.avatars, legs: this.settings.legs, mirror: this.settings.mirror,
      database: this.engine?.status.database ?? null, engine: this.engine?.status.state ?? 'idle',
    };
  }

  private showDebug(): void {
    const e = this.engine, l = e?.latest;
    const rate = this.state.mode === 'xr'
      ? `XR ${this.rate.hz.toFixed(1)} Hz measured · asked ${this.state.targetFps ?? '—'} · session ${this.state.sessionFps ?? '—'}`
      : `render ${this.rate.hz.toFixed(1)} Hz (desktop${this.replay ? `, replaying ${this.replay.clip.name}${this.replayHeldOut ? ', held out' : ''}` : ''})`;
    const lines = [
      rate,
      l ? `engine ${l.engineMs.toFixed(2)} ms · worker latency ${l.latencyMs.toFixed(1)} ms · match ${l.matchWeight.toFixed(2)}` : 'engine: no pose yet',
      `db ${e?.status.database ?? '—'} (${e?.status.state ?? 'none'}${e?.status.backend ? `, ${e.status.backend}` : ''}) · re-solve ${this.arms.framesBehind} fr behind`,
    ];
    const text = lines.join('\n');
    this.debugLabel.set(text);
    if (this.opts.dom.debug) this.opts.dom.debug.textContent = text;
  }

  // ---- test hooks (window.__coolmoves) ----

  /** A copy of what is on screen now, for tests: poses, wrist targets, engine status, panel items. */
  snapshot() {
    const inp = this.input;
    const three = (a: ArrayLike<number>, i: number): [number, number, number] => [a[i], a[i + 1], a[i + 2]];
    const s = this.engine?.status;
    return {
      state: { ...this.state, messages: [...this.state.messages] },
      settings: { ...this.settings },
      engine: s ? { ...s, error: s.error ? { ...s.error } : undefined } : null,
      database: s?.database ?? null,
      latest: this.engine?.latest ? { matchWeight: this.engine.latest.matchWeight, engineMs: this.engine.latest.engineMs, latencyMs: this.engine.latest.latencyMs, seq: this.engine.latest.seq } : null,
      visible: { coolmoves: this.cmVisible, ik: this.ikVisible },
      poses: {
        coolmoves: this.cmVisible ? Array.from(this.cm.shown) : null,
        /** The Worker's latest pose as it arrived, before the arm re-solve. */
        worker: this.engine?.latest ? Array.from(this.engine.latest.pose) : null,
        ik: Array.from(this.ikAvatar.shown),
        ikOffset: [this.ikAvatar.offset.x, this.ikAvatar.offset.y, this.ikAvatar.offset.z],
      },
      input: Array.from(inp),
      wristTargets: {
        left: inp[IN_LEFT_TRACKED] ? three(inp, IN_LEFT_POS) : null,
        right: inp[IN_RIGHT_TRACKED] ? three(inp, IN_RIGHT_POS) : null,
      },
      rejectedPoses: { coolmoves: this.cm.rejectedPoses, ik: this.ikAvatar.rejectedPoses },
      hover: { left: this.panel.hovered('left'), right: this.panel.hovered('right'), mouse: this.panel.hovered('mouse') },
      panelStatus: this.statusLines().map((l) => l.text),
      attribution: this.opts.dom.licence?.textContent ?? '',
      mirror: this.mirror.enabled,
    };
  }

  /** Panel items with their world centres and (desktop camera) screen positions in CSS pixels. */
  panelItems() {
    const rect = this.renderer.domElement.getBoundingClientRect();
    return this.panel.items.filter((i) => i.id).map((i) => {
      const w = this.panel.itemWorld(i.id, new THREE.Vector3())!;
      const p = w.clone().project(this.camera);
      return {
        id: i.id, label: i.label, active: i.active, enabled: i.enabled,
        world: [w.x, w.y, w.z] as [number, number, number],
        screen: [rect.left + (p.x + 1) / 2 * rect.width, rect.top + (1 - p.y) / 2 * rect.height] as [number, number],
      };
    });
  }

  /** World position of (u, ½) within a panel item (for aiming at a slider position). */
  panelPoint(id: string, u: number): [number, number, number] | null {
    const w = this.panel.itemWorld(id, new THREE.Vector3(), u);
    return w ? [w.x, w.y, w.z] : null;
  }

  /** The mirror glass on screen, per eye in XR (left eye first) or for the desktop camera: CSS-pixel rects. */
  mirrorRects(): Array<{ x0: number; y0: number; x1: number; y1: number }> {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const xrCam = this.renderer.xr.isPresenting ? this.renderer.xr.getCamera() : null;
    const cams = xrCam && xrCam.cameras.length ? xrCam.cameras : [this.camera];
    const corners = this.mirror.corners();
    return cams.map((cam, i) => {
      const n = cams.length;
      let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
      for (const c of corners) {
        const p = c.clone().project(cam);
        const sx = rect.left + ((i + (p.x + 1) / 2) / n) * rect.width, sy = rect.top + (1 - p.y) / 2 * rect.height;
        x0 = Math.min(x0, sx); x1 = Math.max(x1, sx); y0 = Math.min(y0, sy); y1 = Math.max(y1, sy);
      }
      const lo = rect.left + (i / n) * rect.width, hi = rect.left + ((i + 1) / n) * rect.width;
      return { x0: Math.max(lo, x0), x1: Math.min(hi, x1), y0: Math.max(rect.top, y0), y1: Math.min(rect.bottom, y1) };
    });
  }

  /** Test hooks for the recovery tests. */
  crashWorker(): void { this.engine?.crashForTest(); }
  killWorker(): void { this.engine?.killForTest(); }
}

/** Ray origin and unit direction (−Z) of a pose. */
function rayFromPose(pose: XRPose, origin: THREE.Vector3, dir: THREE.Vector3): void {
  const p = pose.transform.position, q = pose.transform.orientation;
  origin.set(p.x, p.y, p.z);
  dir.copy(_minusZ).applyQuaternion(_q.set(q.x, q.y, q.z, q.w));
}
