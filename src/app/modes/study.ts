// Study mode (`/?study=1`): the paper's three protocols run in the headset (docs/study.md). It is the play
// mode — the same live source, avatars, room, Worker and calibration — with the panel replaced by the
// study's screens and the display decided by the current step, never by the participant:
//   third person (4.3)  both avatars 1.8 m in front of the participant, side by side, one neutral colour,
//                       labelled A (left) and B (right); which one is CoolMoves is counterbalanced;
//   first person (4.4)  one avatar, embodied, before the mirror and the bag, the same neutral colour.
// Every answer and block boundary is an event written to IndexedDB before the screen changes
// (study/runner.ts), so a reload resumes exactly; a copy goes to the experimenter's console when one is
// connected.
import * as THREE from 'three';
import { J } from '../../engine/skeleton.ts';
import { StudyRunner } from '../../study/runner.ts';
import { configHash, participantId, type StudyConfig } from '../../study/config.ts';
import { EMBODIMENT_ITEMS, PREFERENCE_QUESTIONS } from '../../study/questionnaire.ts';
import { itemsOf } from '../../study/log.ts';
import { makeDataFile, type StudyDataFile } from '../../study/export.ts';
import { AVATAR_COLORS } from '../avatar.ts';
import { CanvasLabel } from '../label.ts';
import { StudyBoard, type BoardView } from '../study/study-board.ts';
import { IdbStudyStore } from '../study/idb-store.ts';
import { fetchConfig, loadActiveConfig } from '../study/active-config.ts';
import { ConsoleBridge } from '../study/console-bridge.ts';
import type { Core } from '../core/core.ts';
import type { FrameContext, FrameSink, Mode } from '../core/types.ts';
import type { StatusLine } from '../panel.ts';
import type { PlayMode } from './play.ts';
import { APP_VERSION } from '../../study/version.ts';

/** One colour for both avatars, so colour cannot tell the conditions apart (config.paperColours restores blue/white). */
export const NEUTRAL_AVATAR_COLOR = 0xb9bec7;
const FRONT = 1.8, HALF_GAP = 0.55;


export interface StudyOptions {
  /** ?config=URL, else the configuration made active on study.html. */
  configUrl: string | null;
  /** ?participant=N (1-based as shown to the experimenter); null asks on the page. */
  participant: number | null;
}

export class StudyMode implements Mode {
  readonly board = new StudyBoard();
  runner: StudyRunner | null = null;
  config: StudyConfig | null = null;
  /** The experimenter's console through the relay (a copy of every event, acknowledged; their commands). */
  bridge: ConsoleBridge | null = null;
  private readonly labels = { a: new CanvasLabel({ widthM: 0.3, heightM: 0.3, font: 220, mono: false, background: 'rgba(20,23,28,0.85)' }), b: new CanvasLabel({ widthM: 0.3, heightM: 0.3, font: 220, mono: false, background: 'rgba(20,23,28,0.85)' }) };
  private readonly layout = { cm: new THREE.Vector3(), ik: new THREE.Vector3() };
  /** Embodiment questionnaires show one item at a time: the one the participant is on. */
  private itemCursor = 0;
  private shownSeconds = -1;
  private error = '';

  constructor(private readonly core: Core, readonly play: PlayMode, private readonly opts: StudyOptions) {
    for (const l of Object.values(this.labels)) { l.mesh.visible = false; core.stage.scene.add(l.mesh); }
  }

  get source() { return this.play.source; }
  get sinks(): readonly FrameSink[] { return this.play.sinks; }

  async start(): Promise<void> {
    this.core.stage.panel.setContent(this.board);
    this.play.controls.set('study:', (id) => { void this.onControl(id); });
    this.show({ title: 'Study', progress: '', body: ['Loading the study…'], timer: null, questions: [], actions: [], note: '' });
    await this.play.start();
    try {
      this.config = this.opts.configUrl ? await fetchConfig(this.opts.configUrl) : loadActiveConfig();
      if (!this.config) throw new Error('no study configuration: make one active on study.html or pass ?config=URL');
      const n = this.opts.participant ?? await askParticipant();
      if (!Number.isInteger(n) || n < this.config.participants.first) throw new Error(`participant number must be an integer ≥ ${this.config.participants.first}`);
      const index = n - this.config.participants.first;
      const store = await IdbStudyStore.open();
      await store.rememberParticipant({ participant: participantId(this.config, index), participantIndex: index, config: this.config, appVersion: APP_VERSION, started: new Date().toISOString() });
      const participant = participantId(this.config, index), config = this.config;
      this.bridge = new ConsoleBridge((d) => this.core.emit('study', d as unknown as Record<string, unknown>), this.play.relay, store,
        () => ({ kind: 'hello', participant, participantIndex: index, config, appVersion: APP_VERSION }));
      await this.bridge.restore(participant);
      const t0 = performance.now();
      this.runner = await StudyRunner.open({
        config: this.config, participantIndex: index, store, appVersion: APP_VERSION,
        session: `${Date.now().toString(36)}${Math.random().toString(36).slice(2, 6)}`,
        clock: { wall: () => new Date().toISOString(), now: () => performance.now() - t0 },
        mirror: this.bridge,
      });
      this.bridge.runner = this.runner;
      this.runner.onChange(() => this.applyStep());
      this.applyStep();
    } catch (e) {
      this.error = (e as Error).message;
      this.show({ title: 'Study cannot start', progress: '', body: [this.error], timer: null, questions: [], actions: [], note: '' });
      this.core.messages.set(`Study: ${this.error}`, 'error');
    }
  }

  beforeFrame(ctx: FrameContext): void { this.play.beforeFrame(ctx); }

  afterFrame(ctx: FrameContext): void {
    this.play.afterFrame(ctx);
    // The paper's studies use skeletal avatars, to judge the motion alone (4.2.1): never a body or a VRM here.
    if (this.core.avatars.kind !== 'skeleton') this.core.avatars.kind = 'skeleton';
    const r = this.runner;
    if (!r) return;
    this.bridge?.tick(ctx.now);
    // The timer: redraw the board only when the shown second changes (the panel redraws on demand).
    if (r.step.seconds > 0) {
      const s = Math.ceil(r.remaining());
      if (s !== this.shownSeconds) { this.shownSeconds = s; this.applyStep(); }
    }
    // A and B float above the two avatars' heads in the third-person layout.
    const a = this.core.avatars;
    if (a.studyLayout) {
      const left = a.studyLayout.cm.x < a.studyLayout.ik.x ? a.cm : a.ik, right = left === a.cm ? a.ik : a.cm;
      for (const [label, av] of [[this.labels.a, left], [this.labels.b, right]] as const) {
        const p = av.shown, h = J.head * 3;
        label.mesh.position.set(p[h] + av.offset.x, p[h + 1] + av.offset.y + 0.42, p[h + 2] + av.offset.z);
        label.mesh.visible = av.visible;
      }
    } else { this.labels.a.mesh.visible = false; this.labels.b.mesh.visible = false; }
  }

  statusLines(): StatusLine[] {
    const r = this.runner;
    const lines = this.play.statusLines();
    if (this.error) return [{ text: `Study: ${this.error}`, tone: 'error' }, ...lines];
    if (!r) return lines;
    return [{ text: `Study ${r.participant}: step ${r.state.step + 1} of ${r.plan.length} (${r.step.label})${r.state.paused ? ', paused' : ''}`, tone: 'info' }, ...lines];
  }

  activate(id: string, u: number): void { this.play.activate(id, u); }

  describe(): Record<string, unknown> {
    const r = this.runner;
    return {
      ...this.play.describe(),
      study: r ? {
        participant: r.participant, step: r.state.step, kind: r.step.kind, label: r.step.label, remaining: r.remaining(),
        canContinue: r.canContinue(), paused: r.state.paused, itemCursor: this.itemCursor,
        answers: Object.fromEntries([...r.state.answers].map(([k, m]) => [k, Object.fromEntries(m)])),
        interrupted: [...r.state.interrupted], labels: { a: this.labels.a.mesh.visible, b: this.labels.b.mesh.visible },
        configHash: this.config ? configHash(this.config) : null,
        console: this.bridge ? { unacked: this.bridge.outbox.size, peakUnacked: this.bridge.peakUnacked, resent: this.bridge.resent, acked: this.bridge.acked, commands: this.bridge.commands, room: this.play.relay.room } : null,
      } : { error: this.error },
    };
  }

  /** This participant's data file from the headset's own IndexedDB copy (the console exports the same). */
  async dataFile(): Promise<StudyDataFile | null> {
    const r = this.runner;
    return r ? makeDataFile(r.config, r.participantIndex, r.participant, APP_VERSION, await r.events()) : null;
  }

  // ---- the steps ----

  private async onControl(id: string): Promise<void> {
    const r = this.runner;
    if (!r) return;
    const [, action, a, b] = id.split(':');
    if (action === 'start') await r.startBlock();
    else if (action === 'continue') { if (await r.continue()) this.itemCursor = 0; }
    else if (action === 'calibrate') this.play.activate('calibrate', 0);
    else if (action === 'prev') this.itemCursor = Math.max(0, this.itemCursor - 1);
    else if (action === 'answer') {
      const value = r.step.questions === 'embodiment' ? Number(b) : b;
      await r.answer(a, value);
      if (r.step.questions === 'embodiment') this.itemCursor = this.nextUnanswered(this.itemCursor + 1);
    }
    this.applyStep();
  }

  private nextUnanswered(from: number): number {
    const r = this.runner!, items = itemsOf(r.step), m = r.state.answers.get(r.step.index);
    for (let k = 0; k < items.length; k++) { const i = (from + k) % items.length; if (!m?.has(items[i])) return i; }
    return Math.min(from, items.length - 1);
  }

  /** Makes the room, the avatars and the board show the current step. */
  private applyStep(): void {
    const r = this.runner, c = this.config;
    if (!r || !c) return;
    const s = r.step, play = this.play, set = play.settings, avatars = this.core.avatars;
    if (s.activity && set.database !== s.activity && play.databases.some((d) => d.name === s.activity)) play.selectDatabase(s.activity);
    const thirdPerson = c.protocol === 'agency' && s.activity !== null;
    if (thirdPerson) {
      const cmLeft = s.coolmovesSide !== 'right';
      this.layout.cm.set(cmLeft ? -HALF_GAP : HALF_GAP, 0, -FRONT);
      this.layout.ik.set(cmLeft ? HALF_GAP : -HALF_GAP, 0, -FRONT);
      avatars.studyLayout = this.layout;
      set.avatars = 'both';
      set.mirror = false;
    } else {
      avatars.studyLayout = null;
      set.avatars = s.condition === 'ik' ? 'ik' : 'coolmoves';
      set.mirror = true;
    }
    const paper = c.paperColours;
    avatars.cm.material.color.setHex(paper ? AVATAR_COLORS.coolmoves : NEUTRAL_AVATAR_COLOR);
    avatars.ik.material.color.setHex(paper ? AVATAR_COLORS.ik : NEUTRAL_AVATAR_COLOR);
    for (const [l, t] of [[this.labels.a, 'A'], [this.labels.b, 'B']] as const) l.set(thirdPerson ? t : '');
    play.applySettings();
    this.show(this.viewOf());
  }

  private viewOf(): BoardView {
    const r = this.runner!, c = this.config!, s = r.step;
    const progress = `${r.participant} · step ${s.index + 1} of ${r.plan.length}`;
    const v: BoardView = { title: '', progress, body: [], timer: null, questions: [], actions: [], note: r.state.paused ? 'Paused by the experimenter.' : '' };
    const cont = (label = 'Continue') => ({ id: 'study:continue', label, enabled: r.canContinue() });
    const activity = s.activity ? s.activity[0].toUpperCase() + s.activity.slice(1) : '';
    switch (s.kind) {
      case 'instructions':
        v.title = 'Welcome';
        v.body = c.protocol === 'agency'
          ? ['You will try several activities. For each, move as if you were doing it; two avatars in front of you, A and B, follow your movements.', 'After each activity you will answer four questions about the two avatars.', 'First stand straight and press Calibrate, then hold your arms out to the sides for a moment.']
          : ['You will box in front of a mirror and a bag in two sessions, with a break between them.', 'After each session you will answer a short questionnaire about the body you saw.', 'First stand straight and press Calibrate, then hold your arms out to the sides for a moment.'];
        v.actions = [{ id: 'study:calibrate', label: 'Calibrate' }, cont('Start')];
        break;
      case 'familiarise': case 'block': {
        const open = r.state.blockOpen;
        v.title = s.kind === 'familiarise' ? `${activity}: get a feel for it` : c.protocol === 'agency' ? `${activity}` : `Session ${s.label.replace('block ', '')}`;
        v.body = [s.kind === 'familiarise' ? 'Move freely and watch how A and B follow you.'
          : c.protocol === 'agency' ? `Perform ${s.activity} movements: ${HINTS[s.activity ?? ''] ?? 'move as in the activity'}.` : 'Box: punch the bag, move as a boxer would, look at yourself in the mirror.'];
        if (r.state.interrupted.has(s.index) && !open) v.body.push('This part was interrupted and starts again from the beginning.');
        v.timer = r.remaining();
        v.actions = open ? [cont()] : [{ id: 'study:start', label: 'Start', enabled: !r.state.paused }];
        break;
      }
      case 'questionnaire':
        if (s.questions === 'preference') {
          v.title = `${activity}: your opinion`;
          v.body = ['Answer each question: A is the avatar on the left, B the one on the right.'];
          const m = r.state.answers.get(s.index);
          v.questions = PREFERENCE_QUESTIONS.map((q) => ({ text: q.text, options: (['A', 'B'] as const).map((x) => ({ id: `study:answer:${q.id}:${x}`, label: x, active: m?.get(q.id) === x })) }));
        } else {
          const m = r.state.answers.get(s.index);
          const k = Math.min(this.itemCursor, EMBODIMENT_ITEMS.length - 1), item = EMBODIMENT_ITEMS[k];
          v.title = 'About the body you saw';
          v.body = [`Statement ${k + 1} of ${EMBODIMENT_ITEMS.length} (${m?.size ?? 0} answered). How much do you agree?`];
          v.questions = [{ text: item.text, caption: ['−3 strongly disagree', 'strongly agree +3'], options: [-3, -2, -1, 0, 1, 2, 3].map((x) => ({ id: `study:answer:${item.id}:${x}`, label: x > 0 ? `+${x}` : String(x), active: m?.get(item.id) === x })) }];
          v.actions = [{ id: 'study:prev', label: '◀ Previous', enabled: k > 0 }];
        }
        v.actions.push(cont());
        break;
      case 'break':
        v.title = 'Break';
        v.body = ['Take a break; you may take the headset off. Press Start, and Continue when the time is up.'];
        v.timer = r.remaining();
        v.actions = r.state.blockOpen ? [cont()] : [{ id: 'study:start', label: 'Start' }];
        break;
      case 'clip':
        v.title = 'Watch'; v.body = ['This step is for the crowd page.']; v.actions = [cont()];
        break;
      case 'done':
        v.title = 'Thank you!';
        v.body = ['The study is complete. Please take off the headset.'];
        break;
    }
    return v;
  }

  private show(v: BoardView): void { this.board.view = v; this.core.stage.panel.invalidate(); this.core.statusChanged(); }
}

const HINTS: Record<string, string> = {
  boxing: 'jabs, hooks, uppercuts, guard your face',
  basketball: 'dribble, pass, shoot, defend',
  climbing: 'climb the ladder hand over hand',
  running: 'run on the spot, swing your arms',
  swimming: 'front crawl and breaststroke arm strokes',
};

/** On the desktop page before entering VR: the experimenter types the participant number. */
function askParticipant(): Promise<number> {
  return new Promise((resolve) => {
    const hud = document.getElementById('hud') ?? document.body;
    const form = document.createElement('form');
    form.id = 'study-participant';
    form.innerHTML = '<label>Participant number <input name="n" type="number" min="0" step="1" required style="width:5em"></label> <button>Start study</button>';
    form.onsubmit = (e) => { e.preventDefault(); const n = Number((form.elements.namedItem('n') as HTMLInputElement).value); form.remove(); resolve(n); };
    hud.append(form);
  });
}
