// The play mode's frame source: an input source (the XR session or a database clip) solved live.
//   input → rounded to float32, InputFilter (tracking noise off the head and wrists)
//         → exaggeration and seated mapping (engine/exaggerate.ts, engine/seated.ts): both avatars get
//           the same transformed frame, and the stream records it
//         → EngineClient.post() (the Worker; never waited for, latest pose wins)
//         → IkSolver.solve() on this thread, this frame (the white avatar)
//         → the Worker's latest pose brought to this frame (arm-resolve.ts)
//         → the StreamFrame, with the display flags the user chose (settings.ts)
import { EngineClient } from '../../worker/client.ts';
import { createInputFrame, type PoseSolver } from '../../engine/types.ts';
import { EngineState, FrameFlag, roundInputToStreamPrecision, type StreamFrame } from '../../stream/frame.ts';
import { ArmResolver } from '../../engine/arm-resolve.ts';
import { Exaggeration } from '../../engine/exaggerate.ts';
import { SeatedMapping } from '../../engine/seated.ts';
import { EnergyMeter } from '../../engine/energy.ts';
import { InputFilter } from '../../engine/input-filter.ts';
import { frameIsFinite } from '../xr-input.ts';
import type { Settings } from '../settings.ts';
import type { FrameContext, FrameSource, InputSource, LiveState } from '../core/types.ts';

/** A CoolMoves pose older than this is not shown (the Worker is stalled or gone). */
export const STALE_MS = 500;

export class LiveSource implements FrameSource {
  /** Where the input comes from this frame; the mode switches it (session start and end). */
  input: InputSource;
  /** True while the input is a headset's (sets FrameFlag.Headset). */
  headset = false;
  /** Called with every finite input frame, as the user made it, before it is transformed and solved. */
  onInput: ((input: Float64Array) => void) | null = null;
  readonly exaggeration = new Exaggeration();
  readonly seated = new SeatedMapping();
  /** The user's own hand energy (before exaggeration), for the automatic tired / happy styles. */
  readonly energy = new EnergyMeter();
  readonly arms = new ArmResolver();
  /** Tracking noise off the head and wrists before anything sees them (the evaluation runs the same). */
  readonly filter = new InputFilter();
  /** This frame's input (the engine's input frame). */
  readonly inputFrame = createInputFrame();
  /** This frame's input as converted from the device, before the filter (tests check the conversion on it). */
  readonly unfilteredInput = createInputFrame();
  private lastPoseSeq = -1;
  private lastPoseAt = -Infinity;

  constructor(
    readonly engine: EngineClient, readonly ik: PoseSolver,
    private readonly settings: Settings, private readonly state: LiveState, input: InputSource,
  ) { this.input = input; }

  /** Forget the temporal state of both solvers and the re-solve (a new session, a new clip). */
  reset(): void { this.ik.reset(); this.engine.reset(); this.arms.reset(); this.seated.reset(); this.energy.reset(); this.filter.reset(); }

  next(ctx: FrameContext, out: StreamFrame): boolean {
    const input = this.inputFrame;
    if (!this.input.read(ctx, input)) return false;
    if (!frameIsFinite(input)) { this.state.nonFinitePoses++; return false; }
    roundInputToStreamPrecision(input);
    this.unfilteredInput.set(input);
    this.filter.apply(input);
    this.onInput?.(input);
    this.energy.push(input);
    const engine = this.engine;
    // Seated running moves at the pace of the clips matched last (the Worker reports it with each pose).
    if (engine.latest) this.seated.setSpeed(engine.latest.matchSpeed);
    this.exaggeration.apply(input, input);
    this.seated.apply(input, input);
    engine.post(input, ctx.now);
    this.arms.remember(input);
    this.ik.solve(input, out.ik);

    // Is there a fresh CoolMoves pose?
    const latest = engine.latest;
    if (latest && latest.seq !== this.lastPoseSeq) { this.lastPoseSeq = latest.seq; this.lastPoseAt = ctx.now; }
    const fresh = !!latest && engine.status.state === 'ready' && ctx.now - this.lastPoseAt < STALE_MS;
    const s = this.settings, choice = s.avatars;
    const cmShown = fresh && choice !== 'ik';
    const ikShown = choice !== 'coolmoves' || !cmShown;
    if (cmShown && latest) this.arms.apply(latest.pose, input, out.coolmoves, latest.inputTime, latest.feet);

    out.seq = (out.seq + 1) >>> 0;
    out.input.set(input);
    out.flags = (cmShown ? FrameFlag.CoolMovesShown : 0) | (ikShown ? FrameFlag.IkShown : 0) |
      (s.legs ? FrameFlag.Legs : 0) | (s.mirror ? FrameFlag.Mirror : 0) | (this.headset ? FrameFlag.Headset : 0);
    out.engineState = EngineState[engine.status.state];
    out.matchWeight = latest?.matchWeight ?? 0;
    out.engineMs = latest?.engineMs ?? 0;
    out.workerLatencyMs = latest?.latencyMs ?? 0;
    return true;
  }
}
