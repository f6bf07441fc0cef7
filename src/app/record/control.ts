// The Record control: a sink that writes every frame the page draws (the pose stream's bytes) and, in the
// play mode, the solver trace (the engine client's and the IK's), into a recording in IndexedDB. The
// headset panel shows it as a row ("● Record" / "■ Stop"), the spectator page as a button.
import { FrameEncoder, encodeEvent, STREAM_VERSION, type EventTypeName, type StreamEvent } from '../../stream/format.ts';
import type { StreamFrame } from '../../stream/frame.ts';
import { Recorder } from '../../recording/recorder.ts';
import { RecordingStore } from '../../recording/store.ts';
import type { TracedSolver } from '../../recording/traced-solver.ts';
import type { EngineClient } from '../../worker/client.ts';
import type { RecordingMeta } from '../../recording/container.ts';
import type { FrameSink } from '../core/types.ts';
import type { PanelRow } from '../panel.ts';
import { version } from '../../../package.json';

export const RECORD_ITEM = 'rec:toggle';

export interface RecordingControlOptions {
  /** Where the session comes from, and what it shows, when recording starts. */
  describe(): { source: RecordingMeta['source']; activity: string; database: string | null };
  /** The play mode's solvers, traced while recording (absent on the spectator page: it solves nothing). */
  solvers?: { engine: EngineClient; ik: TracedSolver };
  /** Something on the control changed (the panel redraws its row). */
  onChange(): void;
  /** A message for the user (start failed, saved). */
  onMessage(text: string, tone: 'ok' | 'warn' | 'error'): void;
}

let storePromise: Promise<RecordingStore> | null = null;
/** One store per page, opened on first use. */
export function recordingStore(): Promise<RecordingStore> {
  storePromise ??= RecordingStore.open();
  return storePromise;
}

export class RecordingControl implements FrameSink {
  recorder: Recorder | null = null;
  /** Resolves when the last recording's final chunk is on disk. */
  stopped: Promise<void> = Promise.resolve();
  private starting = false;
  private readonly encoder = new FrameEncoder('f32');
  private shownSeconds = -1;
  private readonly latestEvents = new Map<EventTypeName, StreamEvent>();

  constructor(private readonly opts: RecordingControlOptions) {}

  get active(): boolean { return !!this.recorder; }

  async toggle(): Promise<void> { if (this.recorder) await this.stop(); else await this.start(); }

  async start(name?: string): Promise<void> {
    if (this.recorder || this.starting) return;
    this.starting = true;
    try {
      const d = this.opts.describe();
      const created = new Date();
      const meta: RecordingMeta = {
        name: name ?? `${d.activity || 'session'} ${created.toISOString().slice(0, 16).replace('T', ' ')}`,
        created: created.toISOString(), activity: d.activity, database: d.database, duration: 0,
        streamVersion: STREAM_VERSION, source: d.source, app: version,
      };
      const rec = await Recorder.start(await recordingStore(), meta);
      // The trace first, so the solvers' starting state is the recording's first record.
      this.opts.solvers?.engine.startTrace(rec);
      this.opts.solvers?.ik.startTrace(rec);
      this.recorder = rec;
      // The events in force (database, settings, calibration…), so the recording describes itself.
      for (const e of this.latestEvents.values()) rec.streamEvent(encodeEvent(e));
      this.opts.onChange();
    } catch (e) {
      this.opts.onMessage(`Could not start recording: ${(e as Error).message}`, 'error');
    } finally {
      this.starting = false;
    }
  }

  async stop(): Promise<void> {
    const rec = this.recorder;
    if (!rec) return;
    this.recorder = null;
    this.opts.solvers?.ik.startTrace(null);
    // The Worker's last trace batch still arrives into the recorder, then it closes.
    this.stopped = (this.opts.solvers?.engine.stopTrace() ?? Promise.resolve()).then(() => rec.stop());
    await this.stopped;
    this.opts.onChange();
    if (rec.lastError) this.opts.onMessage(`Recording "${rec.row.name}" may be incomplete: ${rec.lastError}`, 'error');
    else this.opts.onMessage(`Recorded "${rec.row.name}": ${rec.seconds.toFixed(1)} s, ${rec.frames} frames`, 'ok');
  }

  consume(frame: StreamFrame): void {
    const rec = this.recorder;
    if (!rec) return;
    rec.streamFrame(this.encoder.encode(frame));
    // The panel row shows the running time; redraw it once a second, not every frame.
    const s = Math.floor(rec.seconds);
    if (s !== this.shownSeconds) { this.shownSeconds = s; this.opts.onChange(); }
  }

  /** A stream event (database, settings, calibration, session…, from Core.emit): recorded while recording, and the latest of each type kept. */
  event(e: StreamEvent): void {
    this.latestEvents.set(e.type, e);
    this.recorder?.streamEvent(encodeEvent(e));
  }

  /** The panel's row. */
  panelRow(): PanelRow {
    const rec = this.recorder;
    return {
      label: 'Recording',
      items: [{ id: RECORD_ITEM, label: rec ? `■ Stop (${Math.floor(rec.seconds)} s)` : '● Record', active: !!rec }],
    };
  }
}
