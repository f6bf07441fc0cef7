// Play: the user drives the avatars. In a headset the XR session is the input; on a desktop a held-out
// database clip replayed as the user. Both go through the live solver (sources/live.ts) and feed the
// avatars, the room and the same-browser spectators. This mode owns the databases, the panel's controls,
// the calibration, the session's start and end, and the debug overlay.
import { EngineClient, type EngineStatus } from '../../worker/client.ts';
import { IkSolver, StandingHeightEstimator, TPoseSpanDetector } from '../../engine/ik/index.ts';
import { PROPORTIONS } from '../../engine/ik/proportions.ts';
import { fetchMotionDatabase } from '../../engine/motiondb.ts';
import { IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME } from '../../engine/types.ts';
import { ClipReplay, chooseReplayClip } from '../demo.ts';
import { calibratedHeight, chooseFrameRate } from '../xr-input.ts';
import {
  attributionLine, AUTO, DEFAULT_SETTINGS, defaultDatabase, needsAttribution, parseIndex, prettyName, SLIDERS,
  type AvatarChoice, type DbEntry, type Settings, type SliderId,
} from '../settings.ts';
import { BroadcastTransport } from '../broadcast.ts';
import { StreamSink } from '../stream-out.ts';
import { RelaySender } from '../relay-client.ts';
import { RECORD_ITEM, RecordingControl } from '../record/control.ts';
import { TracedSolver } from '../../recording/traced-solver.ts';
import { ClipSource } from '../sources/clip.ts';
import { LadderSink } from '../sinks/ladder.ts';
import { parseClipLadders, parseLadder, type ClipLadder } from '../ladder.ts';
import { LiveSource } from '../sources/live.ts';
import { rayFromPose, XrSessionSource } from '../sources/xr-session.ts';
import { MESSAGE_LABEL_HOME } from '../core/stage.ts';
import type { Core } from '../core/core.ts';
import type { FrameContext, FrameSink, Mode } from '../core/types.ts';
import type { PanelRow, StatusLine } from '../panel.ts';
import type { EmulatorDriver } from '../emulate.ts';
import { applyFootControl, footParams, footRow } from '../foot-controls.ts';
import { describeFeet } from '../../engine/foot-lock.ts';
import * as THREE from 'three';

export interface PlayOptions {
  /** ?emulate=1: the emulator driver, installed before this page touched navigator.xr. */
  emulator: EmulatorDriver | null;
  /** ?fps=: preferred XR frame rate (used when the device offers it). */
  fps: number;
  /** ?db=: the database to start with. */
  db: string | null;
}

const RETRY_DELAYS_S = [2, 4, 8, 15, 30];
const _o = new THREE.Vector3();
const _d = new THREE.Vector3();

export class PlayMode implements Mode {
  readonly settings: Settings = { ...DEFAULT_SETTINGS };
  readonly engine = new EngineClient();
  readonly live: LiveSource;
  readonly sinks: FrameSink[];
  /** The stream to spectators (and, through its transports, the relay). */
  readonly stream: StreamSink;
  /** The relay room spectators join by its code (src/relay/). */
  readonly relay: RelaySender;
  /** Places the climbing ladder (shown when the database has one). */
  readonly ladder: LadderSink;
  /** The replayed clip's own ladder (desktop replay of a climbing database). */
  private replayLadder: ClipLadder | null = null;
  private ladderKey = '';
  /** Rows other features add to the panel (see PanelRow); redrawn by panelDirty(). */
  readonly panelRows: PanelRow[] = [];
  /** Handlers for panel ids by prefix, tried before the built-in ones (e.g. 'relay:' → the relay's). */
  readonly controls = new Map<string, (id: string, u: number) => void>();
  databases: DbEntry[] = [];
  /** The white avatar's solver; traced while a recording runs. */
  private readonly ik = new TracedSolver(new IkSolver());
  /** The panel's Record control: the drawn frames and both solvers' trace into a recording. */
  readonly recording: RecordingControl;
  private readonly xr: XrSessionSource;
  private readonly clip: ClipSource;
  private readonly tpose = new TPoseSpanDetector();
  /** The seated calibration: the head's height while the user sits still, looking ahead. */
  private readonly seatedHead = new StandingHeightEstimator(90, 30);
  private seatedCalibrating = false;
  private moodCheckedAt = 0;
  private session: XRSession | null = null;
  private savedCamera = new THREE.Vector3();
  private savedTarget = new THREE.Vector3();
  private retry = { name: '', attempt: 0, timer: 0 as ReturnType<typeof setTimeout> | 0 };
  private loadToken = 0;
  private debugShownAt = 0;
  private lastSettings = '';

  constructor(private readonly core: Core, private readonly opts: PlayOptions) {
    this.xr = new XrSessionSource(core.stage, core.state, core.rate);
    this.clip = new ClipSource(() => this.settings.height);
    this.live = new LiveSource(this.engine, this.ik, this.settings, core.state, this.clip);
    this.live.onInput = (input) => { this.watchTPose(input); this.watchSeated(input); };
    this.relay = new RelaySender();
    this.relay.onChange = () => this.panelDirty();
    this.stream = new StreamSink([this.relay, new BroadcastTransport()]);
    this.ladder = new LadderSink(core.stage.ladder, {
      replayCentre: () => this.clip.replay?.centreNow ?? null, height: () => this.settings.height,
    });
    this.recording = new RecordingControl({
      describe: () => ({ source: this.session ? 'xr' : 'desktop', activity: this.currentActivity(), database: this.engine.status.database }),
      solvers: { engine: this.engine, ik: this.ik },
      onChange: () => this.panelDirty(),
      onMessage: (text, tone) => { this.core.messages.note(text); if (tone === 'error') this.core.messages.set(text, 'error'); },
    });
    this.panelRows.push(this.recording.panelRow());
    this.controls.set(RECORD_ITEM, () => { void this.recording.toggle(); });
    this.sinks = [core.avatars, core.room, this.ladder, this.stream, this.recording];
    this.engine.on('status', (s) => this.onEngineStatus(s));
    this.engine.on('error', (s) => this.onEngineError(s));
    this.panelRows.push(footRow(this.settings));
    this.controls.set('foot:', (id) => { applyFootControl(id, this.settings); this.applySettings(); });
    this.applyBody();
    this.applySettings();
  }

  get source(): LiveSource { return this.live; }

  // ---- start-up ----

  async start(): Promise<void> {
    this.lastSettings = ''; // the constructor's applySettings ran before the core had this mode's sinks
    this.applySettings();
    this.setupEnterVr();
    try {
      const res = await fetch(`${import.meta.env.BASE_URL}motiondb/index.json`);
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      this.databases = parseIndex(await res.json()).databases;
    } catch (e) {
      this.databases = [];
      this.core.messages.set(`No database list (motiondb/index.json: ${(e as Error).message}); showing the IK avatar only.`, 'error');
    }
    const first = defaultDatabase({ version: 1, databases: this.databases }, this.opts.db);
    this.panelDirty();
    this.core.state.ready = true;
    if (first) this.selectDatabase(first);
  }

  beforeFrame(ctx: FrameContext): void { this.opts.emulator?.update(ctx.dt); }

  afterFrame(ctx: FrameContext): void {
    if (this.settings.debug && ctx.now - this.debugShownAt > 250) { this.debugShownAt = ctx.now; this.showDebug(); }
    if (this.settings.autoMood && ctx.now - this.moodCheckedAt > 500) { this.moodCheckedAt = ctx.now; this.followMood(); }
  }

  /** Moods on: in a walk or run style, the input-energy meter picks tired, happy or the user's own style. */
  private followMood(): void {
    const s = this.settings, entry = this.databases.find((d) => d.name === s.database);
    if (!entry || entry.kind !== 'style') return;
    const mood = this.live.energy.mood(entry.activity);
    const style = mood === 'normal' ? s.style : mood;
    const pick = this.databases.find((d) => d.kind === 'style' && d.activity === entry.activity && d.style === style);
    if (pick && pick.name !== s.database) this.selectDatabase(pick.name, { keepStyle: true });
  }

  // ---- the XR session ----

  private setupEnterVr(): void {
    const btn = this.core.dom.enterVr;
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
      this.core.messages.set(`Could not enter VR: ${(e as Error).message}`, 'error');
    }
  }

  private async onSessionStart(session: XRSession): Promise<void> {
    const { stage, state } = this.core;
    this.session = session;
    this.savedCamera.copy(stage.camera.position); this.savedTarget.copy(stage.orbit.target);
    stage.orbit.enabled = false;
    await stage.renderer.xr.setSession(session);
    state.mode = 'xr';
    this.core.rate.reset();
    this.live.reset();
    // In the headset the user is the input: no replay, and the engine searches the whole database.
    this.live.input = this.xr;
    this.live.headset = true;
    this.core.avatars.firstPerson = true;
    if (this.clip.replay) { this.clip.set(null); this.engine.exclude(null); }
    state.replayClip = null; state.replayHeldOut = false;
    session.addEventListener('select', (e) => this.onSelect(e as XRInputSourceEvent));
    session.addEventListener('end', () => this.onSessionEnd());
    session.addEventListener('frameratechange', () => { state.sessionFps = session.frameRate ?? null; this.panelDirty(); });
    if (this.core.dom.enterVr) this.core.dom.enterVr.textContent = 'Exit VR';
    this.core.emit('session', { state: 'start', source: 'headset' });
    // Ask for the rate that suits the device; the engine resamples whatever we get, and the overlay shows it.
    const rate = chooseFrameRate(session.supportedFrameRates, this.opts.fps);
    state.targetFps = rate;
    state.sessionFps = session.frameRate ?? null;
    if (rate !== null && typeof session.updateTargetFrameRate === 'function') {
      session.updateTargetFrameRate(rate).then(() => { state.sessionFps = session.frameRate ?? rate; })
        .catch((e) => this.core.messages.set(`Frame rate ${rate} Hz refused: ${(e as Error).message}`, 'warn'));
    }
    this.applySettings();
  }

  private onSessionEnd(): void {
    const { stage, state } = this.core;
    this.session = null;
    state.mode = 'desktop';
    this.core.emit('session', { state: 'end', source: 'headset' });
    this.live.input = this.clip;
    this.live.headset = false;
    this.core.avatars.firstPerson = false;
    stage.orbit.enabled = true;
    stage.camera.position.copy(this.savedCamera); stage.orbit.target.copy(this.savedTarget);
    stage.camera.quaternion.identity();
    stage.orbit.update();
    stage.messageLabel.mesh.position.copy(MESSAGE_LABEL_HOME);
    stage.messageLabel.mesh.rotation.set(0, 0, 0);
    this.xr.end();
    if (this.core.dom.enterVr) this.core.dom.enterVr.textContent = 'Enter VR';
    this.core.rate.reset();
    this.clip.restart();
    this.live.reset();
    this.applySettings();
    // Back on the desktop: replay a clip of the current database again.
    if (this.settings.database) this.selectDatabase(this.settings.database);
  }

  private onSelect(e: XRInputSourceEvent): void {
    const ref = this.core.stage.renderer.xr.getReferenceSpace();
    if (!ref) return;
    const pose = e.frame.getPose(e.inputSource.targetRaySpace, ref);
    if (!pose) return;
    rayFromPose(pose, _o, _d);
    const hit = this.core.stage.panel.hit(_o, _d);
    if (hit && hit.item.id) this.activate(hit.item.id, hit.u);
  }

  // ---- databases and the engine ----

  /** `keepStyle`: the energy meter switched the style, so the user's own choice (settings.style) stays. */
  selectDatabase(name: string, opts: { keepStyle?: boolean } = {}): void {
    if (name === AUTO) { this.selectAuto(); return; }
    const entry = this.databases.find((d) => d.name === name);
    const engine = this.engine, state = this.core.state, msg = this.core.messages;
    if (!entry) return;
    this.settings.database = name;
    this.replayLadder = null; // until this database's replay clip is known
    if (entry.kind === 'style') { this.settings.family = entry.activity; if (entry.style && !opts.keepStyle) this.settings.style = entry.style; }
    if (this.retry.timer) clearTimeout(this.retry.timer);
    if (this.retry.name !== name) this.retry = { name, attempt: 0, timer: 0 };
    this.retry.timer = 0;
    const url = new URL(`${import.meta.env.BASE_URL}motiondb/${entry.file}`, location.href).href;
    const token = ++this.loadToken;
    this.core.emit('database', { name, kind: entry.kind, activity: entry.activity, style: entry.style });
    this.applySettings();
    msg.set(`Loading ${prettyName(entry)}…`, 'info');

    const loadEngine = (): void => {
      engine.load(url).then((r) => {
        if (token !== this.loadToken) return;
        this.retry.attempt = 0;
        msg.set('', 'ok');
        msg.note(`loaded ${r.name}: ${r.windows} windows in ${r.loadMs.toFixed(0)} ms`);
        this.panelDirty();
      }).catch((e: Error & { code?: string }) => {
        if (token !== this.loadToken || e.code === 'superseded') return;
        const delay = RETRY_DELAYS_S[Math.min(this.retry.attempt, RETRY_DELAYS_S.length - 1)];
        this.retry.attempt++;
        msg.set(`${prettyName(entry)} did not load (${e.code ?? 'error'}): ${e.message}. IK avatar only; retrying in ${delay} s.`, 'error');
        this.retry.timer = setTimeout(() => { if (token === this.loadToken) this.selectDatabase(name); }, delay * 1000);
      });
    };

    if (this.session) {
      // In the headset the user is the input: search the whole database.
      this.clip.set(null);
      state.replayClip = null; state.replayHeldOut = false;
      engine.exclude(null);
      loadEngine();
      return;
    }
    // On the desktop a held-out clip of the same database is the input; the engine leaves it out.
    fetchMotionDatabase(url).then(({ db }) => {
      if (token !== this.loadToken) return;
      const { clip, heldOut, from, to } = chooseReplayClip(db);
      this.clip.set(new ClipReplay(db, clip, undefined, { from, to }));
      this.replayLadder = parseClipLadders(db.meta).find((c) => c.clip === clip) ?? null;
      this.syncLadder();
      state.replayHeldOut = heldOut;
      state.replayClip = this.clip.replay!.clip.name;
      engine.exclude(heldOut ? clip : null, { from, to });
      this.ik.reset(); this.live.arms.reset();
      loadEngine();
    }).catch(() => {
      if (token !== this.loadToken) return;
      this.clip.replay = null;
      state.replayClip = null;
      state.replayHeldOut = false;
      engine.exclude(null);
      loadEngine(); // the engine reports the failure in its own words
    });
  }

  /** Auto: the Worker loads every activity database and the detector chooses (engine/auto.ts). */
  private selectAuto(): void {
    const acts = this.databases.filter((d) => d.kind === 'activity');
    const msg = this.core.messages, state = this.core.state;
    if (acts.length === 0) return;
    this.settings.database = AUTO;
    if (this.retry.timer) clearTimeout(this.retry.timer);
    const token = ++this.loadToken;
    const urls = acts.map((d) => ({ name: d.activity, url: new URL(`${import.meta.env.BASE_URL}motiondb/${d.file}`, location.href).href }));
    this.core.emit('database', { name: AUTO, kind: 'activity', activity: AUTO, style: null });
    this.applySettings();
    msg.set(`Loading Auto (${acts.map((d) => d.name).join(', ')})…`, 'info');
    // Auto searches every database whole: on the desktop the replayed clip is not held out.
    this.engine.exclude(null);
    state.replayHeldOut = false;
    this.engine.loadAuto(urls).then((r) => {
      if (token !== this.loadToken) return;
      msg.set('', 'ok');
      msg.note(`loaded Auto: ${r.windows} windows over ${acts.length} activities in ${r.loadMs.toFixed(0)} ms`);
      this.panelDirty();
    }).catch((e: Error & { code?: string }) => {
      if (token !== this.loadToken || e.code === 'superseded') return;
      msg.set(`Auto did not load (${e.code ?? 'error'}): ${e.message}. IK avatar only.`, 'error');
    });
  }

  private onEngineStatus(s: EngineStatus): void {
    // A restarted Worker reloads its database by itself; once it is back, the crash message goes.
    if (s.state === 'ready' && this.core.state.message.startsWith('Engine worker')) {
      this.core.messages.note(`engine worker back: ${s.database} (restart ${s.restarts})`);
      this.core.messages.set('', 'ok');
    }
    this.panelDirty();
  }

  private onEngineError(s: EngineStatus): void {
    const code = s.error?.code ?? 'error';
    if (code === 'worker-crashed' || code === 'worker-stalled') {
      this.core.messages.set(`Engine worker ${code === 'worker-crashed' ? 'crashed' : 'stopped answering'}; restarting it. IK avatar meanwhile.`, 'error');
    }
    this.panelDirty();
  }

  // ---- calibration ----

  /** The second half of the calibration: the arm span, once the user holds a T-pose (or a timeout). */
  private watchTPose(input: Float64Array): void {
    const d = this.tpose;
    if (d.state === 'idle') return;
    d.push(input);
    if (d.state === 'done') {
      this.settings.armSpan = d.armSpan;
      this.applyBody();
      this.core.emit('calibration', { height: this.settings.height, armSpan: this.settings.armSpan });
      this.core.messages.note(`calibrated arm span ${d.armSpan.toFixed(2)} m`);
      this.panelDirty();
    } else if (d.state === 'timeout') {
      this.core.messages.note(`arm span not measured: no T-pose held within ${d.timeoutSeconds} s (press Calibrate to try again)`);
    } else return;
    d.state = 'idle';
  }

  /** The seated calibration, after its press: the seated head height once the head has been still. */
  private watchSeated(input: Float64Array): void {
    if (!this.seatedCalibrating) return;
    this.seatedHead.push(input);
    if (!this.seatedHead.ready) return;
    this.seatedCalibrating = false;
    this.settings.seatedHeadY = this.seatedHead.estimate() * PROPORTIONS.head[1];
    this.core.messages.note(`seated head height ${this.settings.seatedHeadY.toFixed(2)} m (standing ${(PROPORTIONS.head[1] * this.settings.height).toFixed(2)} m)`);
    this.applySettings();
  }

  private applyBody(): void {
    const body = { height: this.settings.height, armSpan: this.settings.armSpan };
    this.ik.setBody(body);
    this.engine.setBody(body);
    this.core.avatars.setHeight(body.height);
  }

  // ---- settings and the panel ----

  /** Makes the room, the engine and the page show the current settings. */
  applySettings(): void {
    const s = this.settings, { stage, dom, state } = this.core;
    stage.mirror.enabled = s.mirror;
    const entry = this.databases.find((d) => d.name === s.database);
    const boxing = !entry || entry.activity === 'boxing';
    for (const b of stage.bags) b.visible = boxing;
    this.syncLadder();
    // On the spot the user's head does not travel as the matched clips do: predict the legs in the body.
    this.engine.setParams({ strength: s.strength, crossfadeSeconds: s.crossfade, ...footParams(s), smoothLegsInWorld: !(s.seated && s.seatedTravel === 'spot') });
    this.live.exaggeration.set(s.exaggeration, s.height);
    this.live.seated.set({ enabled: s.seated, seatedHeadY: s.seatedHeadY, height: s.height, travel: s.seatedTravel });
    this.live.energy.setHeight(s.height);
    const feet = this.panelRows.findIndex((r) => r.label === 'Feet');
    if (feet >= 0) this.panelRows[feet] = footRow(s);
    if (dom.debug) dom.debug.hidden = !s.debug || state.mode === 'xr';
    stage.debugLabel.mesh.visible = s.debug;
    if (!s.debug) stage.debugLabel.set('');
    if (dom.licence) dom.licence.textContent = entry && needsAttribution(entry) ? attributionLine(entry) : '';
    this.panelDirty();
    const shown = { avatars: s.avatars, legs: s.legs, mirror: s.mirror, strength: s.strength, exaggeration: s.exaggeration, seated: s.seated, crossfade: s.crossfade };
    const json = JSON.stringify(shown);
    if (json !== this.lastSettings) { this.lastSettings = json; this.core.emit('settings', shown); }
  }

  /** The activity of the database in use ('' before one is chosen). */
  private currentActivity(): string {
    return this.databases.find((d) => d.name === this.settings.database)?.activity ?? this.settings.database ?? '';
  }

  /** The ladder of the current database (if it has one): the user's in a headset, the replayed clip's own on the desktop. */
  private syncLadder(): void {
    const entry = this.databases.find((d) => d.name === this.settings.database);
    const spec = parseLadder(entry?.ladder), own = this.session ? null : this.replayLadder;
    const key = JSON.stringify([spec, own?.clip ?? null, this.session !== null]);
    if (key === this.ladderKey) return;
    this.ladderKey = key;
    this.ladder.set(spec, own);
  }

  /** The panel shows the current settings, databases, rows and status again. */
  panelDirty(): void {
    const i = this.recording ? this.panelRows.findIndex((r) => r.label === 'Recording') : -1;
    if (i >= 0) this.panelRows[i] = this.recording.panelRow();
    this.core.stage.panel.setView({ settings: this.settings, databases: this.databases, rows: this.panelRows });
    this.core.statusChanged();
  }

  statusLines(): StatusLine[] {
    const out: StatusLine[] = [];
    const s = this.engine.status;
    const db = s.database ?? '—';
    if (s.state === 'ready') out.push({ text: `Engine ready: ${db} (${s.windows} windows${s.restarts ? `, restarted ${s.restarts}×` : ''})`, tone: 'ok' });
    else if (s.state === 'loading') out.push({ text: `Engine loading${this.settings.database ? ` ${this.settings.database}` : ''}…`, tone: 'info' });
    else if (s.state === 'error') out.push({ text: `Engine error: ${s.error?.code ?? ''}`, tone: 'error' });
    else out.push({ text: 'Engine idle', tone: 'info' });
    out.push(this.relayLine());
    const shownActivity = this.engine.latest?.activity;
    if (s.state === 'ready' && this.settings.database === AUTO && shownActivity) out.push({ text: `Auto: ${shownActivity}`, tone: 'ok' });
    if (this.settings.seated) out.push({ text: `Seated: avatar lifted ${this.live.seated.lift.toFixed(2)} m${this.settings.seatedHeadY > 0 ? '' : ' (not calibrated: the head height when seated mode began)'}`, tone: 'info' });
    const m = this.core.messages.line();
    if (m) out.push(m);
    return out;
  }

  /** The room code to give a spectator, and how many watch. */
  private relayLine(): StatusLine {
    const r = this.relay;
    if (r.state === 'open' && r.room) {
      return { text: `Spectate: room ${r.room} — open ${location.host}/?spectator=${r.room}${r.spectators ? ` · ${r.spectators} watching` : ''}`, tone: 'ok' };
    }
    return { text: r.state === 'connecting' ? 'Spectator relay: connecting…' : 'Spectator relay unreachable; retrying', tone: 'info' };
  }

  /**
   * A panel item was chosen. Adding a control: an item in panel.ts layout() (or a PanelRow in
   * `panelRows`) and a branch here, or a handler in `controls` for a row's id prefix.
   */
  activate(id: string, u: number): void {
    const s = this.settings;
    for (const [prefix, run] of this.controls) if (id.startsWith(prefix)) { run(id, u); this.panelDirty(); return; }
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
    else if (id in SLIDERS) SLIDERS[id as SliderId].set(s, Math.min(1, Math.max(0, (u - 0.02) / 0.96)));
    else if (id === 'toggle:seated') {
      s.seated = !s.seated;
      // Seated running needs a locomotion database: from another activity, switch to running.
      const entry = this.databases.find((d) => d.name === s.database);
      const locomotion = entry && (entry.kind === 'style' || entry.activity === 'running');
      const running = this.databases.find((d) => d.kind === 'activity' && d.activity === 'running');
      if (s.seated && !locomotion && running) { this.applySettings(); this.selectDatabase(running.name); return; }
    } else if (id === 'toggle:travel') s.seatedTravel = s.seatedTravel === 'area' ? 'spot' : 'area';
    else if (id === 'toggle:mood') s.autoMood = !s.autoMood;
    else if (id === 'calibrate:seated') {
      this.seatedHead.reset(); this.seatedCalibrating = true;
      this.core.messages.note('seated calibration: sit still and look ahead');
    }
    else if (id === 'calibrate') {
      s.height = calibratedHeight(this.live.input.eyeHeight);
      this.applyBody();
      this.core.emit('calibration', { height: s.height, armSpan: s.armSpan });
      // The arms can't be out while aiming at the button: the press arms the T-pose detector.
      this.tpose.start(this.live.inputFrame[IN_TIME], s.height);
      this.ladder.reanchor(); // the user's ladder stands at their new height's distance, in front of where they are now
      this.core.messages.note(`calibrated height ${s.height.toFixed(2)} m; now hold a T-pose (arms out, level) to measure the arm span`);
    } else return;
    this.applySettings();
  }

  private showDebug(): void {
    const e = this.engine, l = e.latest, state = this.core.state, rate = this.core.rate, replay = this.clip.replay;
    const head = state.mode === 'xr'
      ? `XR ${rate.hz.toFixed(1)} Hz measured · asked ${state.targetFps ?? '—'} · session ${state.sessionFps ?? '—'}`
      : `render ${rate.hz.toFixed(1)} Hz (desktop${replay ? `, replaying ${replay.clip.name}${state.replayHeldOut ? ', held out' : ''}` : ''})`;
    const lines = [
      head,
      l ? `engine ${l.engineMs.toFixed(2)} ms · worker latency ${l.latencyMs.toFixed(1)} ms · match ${l.matchWeight.toFixed(2)}` : 'engine: no pose yet',
      l ? `feet ${describeFeet(l.feet)}${this.settings.footLock ? '' : ' (lock off)'}` : 'feet —',
      `db ${e.status.database ?? '—'} (${e.status.state}${e.status.backend ? `, ${e.status.backend}` : ''}) · re-solve ${this.live.arms.framesBehind} fr behind`,
    ];
    const text = lines.join('\n');
    this.core.stage.debugLabel.set(text);
    if (this.core.dom.debug) this.core.dom.debug.textContent = text;
  }

  // ---- test hooks ----

  describe(): Record<string, unknown> {
    const inp = this.live.inputFrame, raw = this.live.unfilteredInput, s = this.engine.status, l = this.engine.latest;
    const three = (a: ArrayLike<number>, i: number): [number, number, number] => [a[i], a[i + 1], a[i + 2]];
    return {
      settings: { ...this.settings },
      engine: { ...s, error: s.error ? { ...s.error } : undefined },
      database: s.database ?? null,
      latest: l ? { matchWeight: l.matchWeight, matchSpeed: l.matchSpeed, activity: l.activity, engineMs: l.engineMs, latencyMs: l.latencyMs, seq: l.seq, feet: l.feet } : null,
      seated: { lift: this.live.seated.lift, travelled: this.live.seated.travelled },
      energy: this.live.energy.energy,
      /** The Worker's latest pose as it arrived, before the arm re-solve. */
      poses: { worker: l ? Array.from(l.pose) : null },
      input: Array.from(inp),
      relay: { state: this.relay.state, room: this.relay.room, spectators: this.relay.spectators, reconnects: this.relay.reconnects, sent: this.relay.sent, dropped: this.relay.dropped },
      ladder: this.core.stage.ladder.visible ? { placement: this.ladder.placement, shape: this.core.stage.ladder.shape, spec: this.core.stage.ladder.spec } : null,
      wristTargets: {
        left: inp[IN_LEFT_TRACKED] ? three(inp, IN_LEFT_POS) : null,
        right: inp[IN_RIGHT_TRACKED] ? three(inp, IN_RIGHT_POS) : null,
        /** The same targets before the input filter: the controller poses converted, nothing else. */
        unfiltered: { left: raw[IN_LEFT_TRACKED] ? three(raw, IN_LEFT_POS) : null, right: raw[IN_RIGHT_TRACKED] ? three(raw, IN_RIGHT_POS) : null },
      },
    };
  }

  crashWorker(): void { this.engine.crashForTest(); }
  killWorker(): void { this.engine.killForTest(); }
}
