// The app's shape (docs/app.md "Architecture"): one core owns the renderer, the scene and the frame
// loop; each frame the page mode's source fills a StreamFrame and the mode's sinks consume it.
import type { StreamFrame } from '../../stream/frame.ts';
import type { StreamEvent } from '../../stream/format.ts';
import type { StatusLine } from '../panel.ts';

/** What every source and sink is told about the frame being drawn. One object, refilled each frame. */
export interface FrameContext {
  /** performance.now() at the start of the frame, ms. */
  now: number;
  /** Seconds since the previous frame (0 on the first). */
  dt: number;
  /** The animation loop's timestamp, ms. */
  timeMs: number;
  /** This frame's XRFrame while a session runs. */
  xrFrame: XRFrame | undefined;
}

/** Produces this frame's StreamFrame (false: nothing new to draw this frame). */
export interface FrameSource {
  next(ctx: FrameContext, out: StreamFrame): boolean;
}

/** Consumes the frame a source produced: draws it, sends it, records it. */
export interface FrameSink {
  consume(frame: StreamFrame, ctx: FrameContext): void;
  /** Events (database, settings, calibration, study, session): sinks that send or store them take them here. */
  event?(e: StreamEvent): void;
}

/** An input source of the play mode: fills the engine's input frame (XR session, database clip, idle). */
export interface InputSource {
  /** Fills `input`; false when there is no input this frame (e.g. no viewer pose). */
  read(ctx: FrameContext, input: Float64Array): boolean;
  /** Eye height above the floor (m) at the last read, for the height calibration. */
  readonly eyeHeight: number;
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

/**
 * A page mode (play, spectate, replay, study): picks its source and sinks, owns its panel and messages.
 * The core calls these; everything else is the mode's own business.
 */
export interface Mode {
  /** Read by the core every frame, so a mode may switch sources (play: the XR session or the clip). */
  readonly source: FrameSource;
  readonly sinks: readonly FrameSink[];
  start(): Promise<void>;
  /** Before the source runs (e.g. the emulator's keyboard driver). */
  beforeFrame?(ctx: FrameContext): void;
  /** After the sinks, before rendering (e.g. the debug overlay). */
  afterFrame?(ctx: FrameContext): void;
  /** The status lines under the panel's controls and on the page. */
  statusLines(): StatusLine[];
  /** A panel item was activated (controller ray + trigger, pinch, mouse click). */
  activate?(id: string, u: number): void;
  /** The mode's part of the test snapshot (window.__coolmoves.snapshot()). */
  describe(): Record<string, unknown>;
}
