// The per-frame CoolMoves pipeline (paper 3.1.3–3.1.5): live featurisation → per-hand k-NN → yaw
// alignment → inverse-distance blending → match-weighted moving average → the user's body under the
// headset, with the IK baseline as the one-to-one end of the strength dial and as the fallback when
// nothing in the database is close. Pure TypeScript over typed arrays; allocation-free per frame.
import type { MotionDatabase } from './dbtypes.ts';
import { windowPoseRow } from './dbtypes.ts';
import {
  IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS, IN_TIME, IN_LEFT_TRACKED, IN_RIGHT_TRACKED,
  DEFAULT_BODY, type BodyCalibration, type PoseSolver,
} from './types.ts';
import { J, JOINT_COUNT, LEFT_ARM, PARENTS, RIGHT_ARM, POSE_FLOATS } from './skeleton.ts';
import type { KnnIndex, SearchBackend } from './search/index-types.ts';
import { DEFAULT_BACKEND } from './search/build.ts';
import { alignmentWeights, kovarYaw, rotateYaw } from './align.ts';
import { blendPoses, inverseDistanceWeights } from './blend.ts';
import { ewmaStep, matchWeight, MW_DIST, MW_MIN, MW_SCALE, MW_STEPS, MW_STEP_WEIGHT, MW_WEIGHT } from './smooth.ts';
import {
  clipsKept, enforceBoneLengths, HINGES, limitHingeAngle, setHingeLimit, referenceHeight, relativeBoneLengths, translateJointTo, userBoneLengths, standingHeadRatio, dbConventionHeight,
} from './retarget.ts';
import { windowHeadHeights, withHeadHeight } from './head-height.ts';
import { LiveFeaturiser, normaliseFeature, yawOfQuat, type HandWindow } from './features.ts';
import { twoBone } from './ik/two-bone.ts';
import { DEFAULT_FOOT_LOCK, FootLock, FL_DT, FL_HEAD_SPEED, FL_STEP_WEIGHT, FL_MIX, FL_WEIGHT_L, FL_WEIGHT_R, FL_YAW, type FootLockParams } from './foot-lock.ts';
import { CONTACT_LEFT_FOOT, CONTACT_LEFT_TOES, CONTACT_RIGHT_FOOT, CONTACT_RIGHT_TOES } from './dbtypes.ts';

/** The joints smoothLegsInWorld predicts in the world. Not the hips and thighs: the bones are rebuilt from the
 * hips, so moving the hips with the legs would only translate the body, which is then hung from the head. */
const WORLD_LEG_JOINTS = Int8Array.from([J.leftLowerLeg, J.leftFoot, J.leftToes, J.rightLowerLeg, J.rightFoot, J.rightToes]);
export interface AccentParams extends FootLockParams {
  kLeft: number;
  kRight: number;
  /** Largest normalised full-feature distance a match may have; Infinity disables the threshold. */
  threshold: number;
  /** 0 = the IK avatar, 1 = full CoolMoves. */
  strength: number;
  align: boolean;
  smooth: boolean;
  /** Use Kovar's centred (rigid-transform) form, as the paper's equation; false turns about the head. */
  alignCentred: boolean;
  /** 0…1: the fraction of Kovar's residual yaw applied (1 = the closed form's full turn). */
  alignStrength: number;
  /** Match distance at which the smoothing weight has fallen to 1/e. */
  smoothScale: number;
  /** The smoothing weight never drops below this (per 90 Hz step), so the pose can't freeze. */
  smoothMin: number;
  /** 0…1: how far the wrists are pulled from the blended pose onto the tracked hands. */
  handPull: number;
  /** Seconds for the move to (and back from) the IK pose when no match is within the threshold. */
  fallbackSeconds: number;
  /** Elbows and knees never fold tighter than this (degrees). */
  minHingeDegrees: number;
  /**
   * Weight of the head-height feature group (head height / body height, head-height.ts) in the search,
   * in normalised feature units per body height; 0 leaves it out. Changing it rebuilds the indexes.
   */
  heightWeight: number;
  /** Keep the feet out of the floor (y = 0) by bending the legs, as a planted foot would. */
  floorContact: boolean;
  /** Scale the user by head joint height in the database's convention (dbConventionHeight), not by the bare height. */
  headScale: boolean;
  /** Smoothing predicts with the matched clips' own motion before it averages (see alignAndBlend). */
  smoothPredict: boolean;
  /**
   * With smoothPredict: the knees, ankles and toes are predicted in the world — they move as the matched
   * clips' legs move in their world, less the user's head motion — so a foot the clip keeps planted stays
   * planted while the user's head sways (the rest of the body hangs from the head).
   */
  smoothLegsInWorld: boolean;
  /**
   * With smoothLegsInWorld: the knees, ankles and toes are pulled towards the frame's blend at this fraction
   * (0…1] of the rest of the pose's smoothing weight. Below 1 the legs keep more of their world-space
   * prediction — a foot the matched clips keep planted stays where it is while the head sways over it — and
   * the blend, hung from the head, corrects them only slowly (a complementary filter: the clips' own leg
   * motion at high frequencies, the head-hung pose at low ones).
   */
  smoothLegPull: number;
  /**
   * With smoothLegsInWorld: the time constant (s) of the moving average of how much further the matched clips'
   * heads move per frame than the user's; that lasting part (the clips travel, the user runs in place) is taken
   * off the legs' world-space prediction, which keeps the sways and steps.
   */
  smoothLegTravelSeconds: number;
}

/**
 * threshold 20: the largest 99.5th percentile, over the shipped activities, of the held-out frames' nearest
 * match distance in their own database on the tuning split (docs/evaluation.md, "Fallback"): the fallback
 * stays off for in-activity motion and takes over for input unlike every window.
 */
export const DEFAULT_ACCENT_PARAMS: AccentParams = {
  kLeft: 20, kRight: 20, threshold: 20, strength: 1, align: true, smooth: true, alignCentred: false, alignStrength: 0.5,
  smoothScale: 3, smoothMin: 0.2, handPull: 1, fallbackSeconds: 0.25, minHingeDegrees: 15, heightWeight: 120, floorContact: true, headScale: true, smoothPredict: true, smoothLegsInWorld: true, smoothLegPull: 0.6, smoothLegTravelSeconds: 4,
  ...DEFAULT_FOOT_LOCK,
};

const PARAM_KEYS = Object.keys(DEFAULT_ACCENT_PARAMS) as Array<keyof AccentParams>;

/**
 * An engine's own copy of its parameters. Every copy comes from this one constructor with the keys in one order,
 * so all copies share one hidden class and the frame path reads a parameter behind a single map check. Copies made
 * by object spread took their layout from when they were made (V8's slack tracking gave the first a 4-field object,
 * later ones 21 fields in the object), so two engines in one process — Auto's four, the bench's engine beside its
 * brute-force twin, an engine after a database switch — made every parameter read polymorphic, and a polymorphic
 * read of a number field boxes it: 850 bytes a frame on basketball in `npm run bench`.
 */
class ParamsRecord {
  constructor(src: AccentParams) {
    const self = this as unknown as Record<string, unknown>;
    for (let i = 0; i < PARAM_KEYS.length; i++) self[PARAM_KEYS[i]] = src[PARAM_KEYS[i]];
  }
}
const paramsRecord = (src: AccentParams): AccentParams => new ParamsRecord(src) as unknown as AccentParams;

/** A frame's profile, in ms, when `profile` is on: featurise, search, align + blend, the rest. */
export const STAGES = ['featurise', 'search', 'alignBlend', 'finish'] as const;

export interface AccentuatorOptions {
  /** The one-to-one solver: the strength dial's other end and the fallback. */
  ik: PoseSolver;
  /** Builds one hand's index over a database's features (engine/search/build.ts). */
  buildIndex: (backend: SearchBackend | undefined, features: MotionDatabase['left'], keep: Uint8Array | null) => KnnIndex;
  backend?: SearchBackend;
  params?: Partial<AccentParams>;
  /**
   * Build the default (exact) index off the critical path: every (re)build first installs the exact
   * brute-force scan, which costs nothing to build and returns the very same rows, and upgradeIndex()
   * then builds the real index one hand per call, between frames (the Worker does this, so the first pose
   * does not wait for the trees). Other backends are built at once as usual.
   */
  deferIndex?: boolean;
}

const MAX_K = 64;
// Slots of Accentuator.f.
const F_DT = 0, F_LAST_TIME = 1, F_FALLBACK = 2, F_MIX = 3, F_T0 = 4, F_HEAD_Y = 5, F_TO_DB = 6;
/** How far each arm has gone over to the IK solver's arm because its hand found no window (0…1). */
const F_ARM_IK = 7; // left, right at F_ARM_IK + 1
const F_SPEED = 9;
/**
 * The user's height in the database's convention (dbConventionHeight with headScale, else the calibrated height):
 * every comparison of the user's size with the database's subjects uses it — the bones, the query's scale, the
 * head-height feature, the matched poses' scale — so a user is not scaled one way and searched another.
 */
const F_USER_H = 10, F_SLOTS = 11;
/** Source frames each side of a window's last frame over which its clip's travel speed is averaged (≈ 0.5 s). */
const SPEED_SPAN = 45;
const HAND_POS = 27; // 9 samples × xyz
/** A head that moves further than this between two frames has teleported: the history is meaningless. */
const TELEPORT_METRES = 1;

export class Accentuator implements PoseSolver {
  readonly db: MotionDatabase;
  params: AccentParams;
  /** The frame's global match weight (the smoothing weight before frame-rate conversion), 0 when none. */
  get matchWeight(): number { return this.mw[MW_WEIGHT]; }
  /** How far the output has gone over to the IK pose because nothing matched (0…1). */
  get fallback(): number { return this.f[F_FALLBACK]; }
  /** How far the left (0) or right (1) arm has relaxed to the IK arm because its hand is untracked or unmatched. */
  armRelaxed(side: 0 | 1): number { return this.f[F_ARM_IK + side]; }
  /**
   * The last frame's matches' horizontal travel speed in their clips, m/s at the user's scale (the
   * match-weighted mean of both hands): how fast seated running moves the avatar (seated.ts).
   */
  get matchSpeed(): number { return this.f[F_SPEED]; }
  /**
   * The last frame's nearest match distance over both hands (normalised feature units, the threshold's),
   * Infinity when no hand matched: the frame falls back exactly when this exceeds the threshold.
   */
  get nearestDistance(): number {
    let best = Infinity;
    for (let h = 0; h < 2; h++) for (let m = 0; m < this.matches[h]; m++) if (this.dist[h][m] < best) best = this.dist[h][m];
    return best;
  }
  /** Matches used by the last frame, per hand. */
  readonly matches = new Int32Array(2);
  profile = false;
  /**
   * Planted feet held where they landed (foot-lock.ts): its contact, locked and weight arrays are the frame's
   * per-foot state (the panel's overlay reads them). Inactive where the database has no contact labels.
   */
  readonly footLock = new FootLock();
  /**
   * A diagnostic input the app never sets: when set, its two entries (left, right, 0…1) replace the matched
   * windows' blended contact weights before the foot lock reads them (eval/foot-diag.ts --oracle-engine feeds it
   * the truth's planted flags, to measure the engine's own lock with contact it could not have).
   */
  contactOverride: Float64Array | null = null;
  readonly timings = new Float64Array(STAGES.length);

  private readonly opts: AccentuatorOptions;
  private backendName: SearchBackend | undefined;
  private indexL!: KnnIndex;
  private indexR!: KnnIndex;
  /** Hands whose deferred index is still the brute-force stand-in (deferIndex). */
  private pendingHands = 0;
  private readonly featuriser: LiveFeaturiser;
  private body: BodyCalibration = { ...DEFAULT_BODY };
  /** Height and proportions learnt from the searchable clips only: a held-out trial teaches nothing. */
  private refHeight!: number;
  /** The searchable subjects' standing head joint height / META height (standingHeadRatio). */
  private headRatio = 0;
  private relLengths!: Float64Array;
  private readonly lengths = new Float64Array(JOINT_COUNT);
  private readonly mixedLengths = new Float64Array(JOINT_COUNT);
  /** Each subject's standing height (m), falling back to the database's reference height. */
  private readonly subjectHeight: Float64Array;
  /** Raw head-relative positions of both hands for every window (N × 54), for the alignment. */
  private readonly windowHands: Float32Array;
  /** Each window's clip's horizontal travel speed around it (m/s at the capture subject's scale). */
  private readonly windowSpeed: Float32Array;

  // Per-frame scratch, preallocated.
  private readonly raw = new Float32Array(81);
  /** The query: 81 normalised hand features and, last, the weighted head height. */
  private readonly norm = new Float32Array(82);
  /** Per window: the database head's yaw at its last frame (headYaw feature frame). */
  private readonly windowYaw: Float64Array;
  /** Per window: head height / subject height, for the head-height group. */
  private readonly headHeights: Float32Array;
  /** The features the indexes search: the database's, with the head-height group when its weight > 0. */
  private searchLeft!: MotionDatabase['left'];
  private searchRight!: MotionDatabase['left'];
  private searchWeight = NaN;
  private keep: Uint8Array | null = null;
  private readonly query = new Float32Array(54);
  private readonly rows = [new Int32Array(MAX_K), new Int32Array(MAX_K)];
  private readonly dist = [new Float32Array(MAX_K), new Float32Array(MAX_K)];
  private readonly weights = [new Float64Array(MAX_K), new Float64Array(MAX_K)];
  private readonly candidates = [new Float32Array(MAX_K * POSE_FLOATS), new Float32Array(MAX_K * POSE_FLOATS)];
  /** Per candidate: its pose's motion over the next frame (smoothPredict), aligned like the pose. */
  private readonly candidateMotion = [new Float32Array(MAX_K * POSE_FLOATS), new Float32Array(MAX_K * POSE_FLOATS)];
  private readonly ahead = new Float32Array(POSE_FLOATS);
  /** The blended motion per 90 Hz frame of the last frame's matches. */
  private readonly motion = new Float32Array(POSE_FLOATS);
  private readonly c = alignmentWeights(9);
  private readonly blended = new Float32Array(POSE_FLOATS);
  private readonly smoothed = new Float32Array(POSE_FLOATS);
  /** The last pose before the wrists were pulled onto the tracked hands (the evaluation's rawHandCm). */
  readonly unpulled = new Float32Array(POSE_FLOATS);
  private readonly ikPose = new Float32Array(POSE_FLOATS);
  /** The IK solver's pose of the last frame (the fallback's target; read-only). */
  get ik(): Float32Array { return this.ikPose; }
  private readonly scratch = new Float32Array(POSE_FLOATS);
  private readonly lastGood = new Float32Array(POSE_FLOATS);
  private hasSmoothed = false;
  private hasLastGood = false;
  /** Per-frame real values (slots F_*), in an array so no stage passes a double across a call. */
  private readonly f = new Float64Array(F_SLOTS);
  /** matchWeight's inputs and outputs (smooth.ts MW_*). */
  private readonly mw = new Float64Array(6);
  /**
   * The threshold as an already-boxed number: a generic (tagged) array holds it as a heap object, so
   * passing it to the search on every frame allocates nothing, where a double field would be re-boxed.
   */
  private readonly thresholdArg: unknown[] = [Infinity, null];
  /** twoBone's arguments. */
  private readonly limbArgs = new Float64Array(9);
  /** The current match's yaw and scale, for rotateYaw. */
  private readonly rot = new Float64Array(2);
  /** cos and sin of the smallest hinge angle allowed. */
  private readonly hingeLimit = new Float64Array(2);
  private readonly lastHead = new Float64Array(3);
  private hasHead = false;
  /** The input head's displacement since the last frame (m), for smoothLegsInWorld. */
  private readonly headStep = new Float64Array(3);
  /** The lasting part of (the clips' head step − the user's) per frame (smoothLegTravelSeconds), m. */
  private readonly travel = new Float64Array(3);
  /** The smoothed legs before this frame's pull (smoothLegPull). */
  private readonly legPrev = new Float32Array(3 * WORLD_LEG_JOINTS.length);

  constructor(db: MotionDatabase, opts: AccentuatorOptions) {
    this.db = db;
    this.opts = opts;
    this.params = paramsRecord({ ...DEFAULT_ACCENT_PARAMS, ...opts.params });
    this.normaliseParams();
    this.featuriser = new LiveFeaturiser({ sampleRate: db.meta.sampleRate, windowSize: db.meta.windowSize, featureFrame: db.meta.featureFrame });
    this.refHeight = referenceHeight(db); // for subjects without a height; rebuild() learns the rest
    this.subjectHeight = Float64Array.from(db.meta.subjects, (s) => (s.height > 0 ? s.height : this.refHeight));
    this.windowHands = denormalisedHandPositions(db);
    this.windowSpeed = windowTravelSpeeds(db);
    this.headHeights = windowHeadHeights(db);
    this.windowYaw = new Float64Array(db.windows);
    for (let w = 0; w < db.windows; w++) {
      const q = windowPoseRow(db, w) * 7 + 3, hd = db.head;
      const yaw = yawOfQuat(hd[q], hd[q + 1], hd[q + 2], hd[q + 3]);
      this.windowYaw[w] = Number.isFinite(yaw) ? yaw : 0; // 0 where the head looks straight up or down
    }
    this.backendName = opts.backend;
    this.f[F_LAST_TIME] = NaN;
    this.rebuild(null);
    this.setBody(DEFAULT_BODY);
  }

  /** Rebuilds both indexes, keeping only the windows `keep` marks (null: all). */
  rebuild(keep: Uint8Array | null, backend: SearchBackend | undefined = this.backendName): void {
    this.backendName = backend;
    // Always, not only for a new mask: a caller may have changed the same array in place.
    this.learnProportions(keep);
    this.keep = keep;
    const w = this.params.heightWeight;
    if (w !== this.searchWeight) {
      this.searchWeight = w;
      this.searchLeft = w > 0 ? withHeadHeight(this.db.left, this.headHeights, w) : this.db.left;
      this.searchRight = w > 0 ? withHeadHeight(this.db.right, this.headHeights, w) : this.db.right;
    }
    const defer = this.opts.deferIndex === true && (backend === undefined || backend === DEFAULT_BACKEND);
    const now = defer ? 'brute' : backend;
    this.indexL = this.opts.buildIndex(now, this.searchLeft, keep);
    this.indexR = this.opts.buildIndex(now, this.searchRight, keep);
    this.pendingHands = defer ? 2 : 0;
  }

  /**
   * deferIndex: builds the next hand's real index in place of its brute-force stand-in. Returns true while
   * a hand is still waiting. Both are exact, so the poses before, between and after are the same.
   */
  upgradeIndex(): boolean {
    if (this.pendingHands === 0) return false;
    const left = this.pendingHands === 2;
    const index = this.opts.buildIndex(this.backendName, left ? this.searchLeft : this.searchRight, this.keep);
    if (left) this.indexL = index; else this.indexR = index;
    return --this.pendingHands > 0;
  }

  /** True while a deferred index is still being stood in for by the brute-force scan. */
  get indexPending(): boolean { return this.pendingHands > 0; }

  /** Height and bone proportions from the clips that `keep` leaves searchable, and the bones rescaled. */
  private learnProportions(keep: Uint8Array | null): void {
    const clips = clipsKept(this.db, keep);
    this.refHeight = referenceHeight(this.db, clips);
    this.relLengths = relativeBoneLengths(this.db, clips);
    this.headRatio = standingHeadRatio(this.db, clips);
    this.scaleBones();
  }

  /**
   * The user's bones: the database's proportions times the user's height, and, when the arm span was
   * calibrated, arms of the user's own length (chest to wrist: half the T-pose wrist distance). The live
   * hand features are brought to the database's size by the height alone: scaling them by the reach
   * instead changed nothing measurable (tuning split, docs/evaluation.md).
   */
  private scaleBones(): void {
    // The user in the database's height convention (head joint to head joint), so a database whose "height"
    // is a head-top marker and a user whose height is eyes + 0.10 m are scaled alike (docs/evaluation.md).
    const h = this.params.headScale ? dbConventionHeight(this.body.height, this.headRatio) : this.body.height;
    userBoneLengths(this.relLengths, this.body, this.lengths, h);
    this.f[F_TO_DB] = this.refHeight / h;
    this.f[F_USER_H] = h;
  }

  /** The backend searched once any deferred build is done. */
  get backend(): string { return this.pendingHands > 0 ? (this.backendName ?? DEFAULT_BACKEND) : this.indexL.backend; }

  /** The height (m) the database's features are at (its searchable subjects' mean): queries are scaled to it. */
  get referenceHeight(): number { return this.refHeight; }

  /**
   * For activity detection (detect.ts): per hand, the smallest distance over this frame's k matches between
   * the live window and the windows matched, both raw features in body heights (the database's by its
   * reference height, the user's by their height in the database's convention, F_USER_H), divided per dimension by `scale` (81 floats, shared by every
   * database compared; a non-finite entry leaves that dimension out). out[at + h] is NaN for a hand without
   * matches. Same cost as a second look at the k matches; allocation-free.
   */
  matchDistanceIn(scale: Float32Array, out: Float64Array, at: number): void {
    const live = this.featuriser.output;
    const invUser = 1 / this.f[F_USER_H], invDb = 1 / this.refHeight;
    for (let h = 0; h < 2; h++) {
      const n = this.matches[h];
      out[at + h] = Number.NaN;
      if (n === 0) continue;
      const win: HandWindow = h === 0 ? live.left : live.right;
      const hand = h === 0 ? this.db.left : this.db.right;
      const d = hand.dims, feats = hand.features, off = hand.offset, sc = hand.scale;
      let nearest = Infinity;
      for (let m = 0; m < n; m++) {
        const o = this.rows[h][m] * d;
        let sum = 0;
        for (let i = 0; i < 81; i++) {
          const c = scale[i], si = sc[i];
          if (!(c > 0 && c < Infinity) || !(si < Infinity)) continue;
          const e = (win.raw[i] * invUser - (feats[o + i] * si + off[i]) * invDb) / c;
          sum += e * e;
        }
        if (sum < nearest) nearest = sum;
      }
      out[at + h] = Math.sqrt(nearest);
    }
  }

  setParams(p: Partial<AccentParams>): void {
    const weightBefore = this.params.heightWeight, headScaleBefore = this.params.headScale;
    this.params = paramsRecord({ ...this.params, ...p });
    this.normaliseParams();
    if (this.params.heightWeight !== weightBefore) this.rebuild(this.keep);
    // The user's height convention decides the bones and the scale the frame reads (scaleBones).
    else if (this.params.headScale !== headScaleBefore) this.scaleBones();
  }

  /** Clamps the parameters into range (k within the scratch arrays) and derives what the frame reads. */
  private normaliseParams(): void {
    const P = this.params;
    if (!(P.heightWeight >= 0)) P.heightWeight = 0;
    P.kLeft = clampInt(P.kLeft, 1, MAX_K);
    P.kRight = clampInt(P.kRight, 1, MAX_K);
    P.strength = clamp01(P.strength);
    P.handPull = clamp01(P.handPull);
    P.alignStrength = clamp01(P.alignStrength);
    this.thresholdArg[0] = P.threshold > 0 ? P.threshold : 0;
    setHingeLimit(this.hingeLimit, (P.minHingeDegrees * Math.PI) / 180);
  }

  setBody(body: BodyCalibration): void {
    const h = Number.isFinite(body.height) && body.height > 0.5 && body.height < 2.6 ? body.height : DEFAULT_BODY.height;
    this.body = { height: h, armSpan: body.armSpan };
    this.scaleBones();
    this.opts.ik.setBody(this.body);
  }

  reset(): void {
    this.featuriser.reset();
    this.opts.ik.reset();
    this.hasSmoothed = false;
    this.travel.fill(0);
    this.hasLastGood = false;
    this.hasHead = false;
    this.footLock.reset();
    this.f[F_FALLBACK] = 0;
    this.f[F_ARM_IK] = 0; this.f[F_ARM_IK + 1] = 0;
    this.f[F_SPEED] = 0;
    this.f[F_LAST_TIME] = NaN;
  }

  // solve() is split into stage methods that pass no floating-point values as arguments or results:
  // V8 boxes a double (a heap allocation) whenever it crosses a call it did not inline, and a frame must
  // allocate nothing. Doubles travel between stages in fields and typed arrays instead.
  solve(input: Float64Array, out: Float32Array): void {
    const prof = this.profile;
    if (prof) this.stamp(-1);
    this.beginFrame(input);
    this.featurise(input);
    if (prof) this.stamp(0);
    this.search();
    if (prof) this.stamp(1);
    this.alignAndBlend();
    if (prof) this.stamp(2);
    this.updateFallback();
    this.compose(input, out);
    this.guard(out);
    if (prof) this.stamp(3);
  }

  private stamp(stage: number): void {
    const t = performance.now();
    if (stage >= 0) this.timings[stage] = t - this.f[F_T0];
    this.f[F_T0] = t;
  }

  /** Frame time step; a teleported head (or the first frame) starts the history afresh. */
  private beginFrame(input: Float64Array): void {
    const hx = input[IN_HEAD_POS], hy = input[IN_HEAD_POS + 1], hz = input[IN_HEAD_POS + 2];
    const headOk = Number.isFinite(hx) && Number.isFinite(hy) && Number.isFinite(hz) && Math.abs(hx) + Math.abs(hy) + Math.abs(hz) < 1e4;
    this.headStep[0] = 0; this.headStep[1] = 0; this.headStep[2] = 0;
    if (headOk) {
      const dx = hx - this.lastHead[0], dy = hy - this.lastHead[1], dz = hz - this.lastHead[2];
      if (this.hasLastGood && dx * dx + dy * dy + dz * dz > TELEPORT_METRES * TELEPORT_METRES) {
        this.featuriser.reset();
        this.hasSmoothed = false;
        this.travel.fill(0);
        this.footLock.reset(); // the body jumped with the head: planted feet go with it, no blend
      } else if (this.hasHead) {
        this.headStep[0] = dx; this.headStep[1] = dy; this.headStep[2] = dz;
      }
      this.lastHead[0] = hx; this.lastHead[1] = hy; this.lastHead[2] = hz;
      this.hasHead = true;
    }
    const f = this.f;
    const time = input[IN_TIME];
    let dt = Number.isFinite(time) && Number.isFinite(f[F_LAST_TIME]) ? time - f[F_LAST_TIME] : 1 / 90;
    if (!(dt > 0)) dt = 1 / 90;
    if (dt > 1) dt = 1;
    if (Number.isFinite(time)) f[F_LAST_TIME] = time;
    f[F_DT] = dt;
  }

  /** The live window of both hands, at the database's scale: a taller user's hands sweep further. */
  private featurise(input: Float64Array): void {
    const live = this.featuriser.update(input);
    const hy = input[IN_HEAD_POS + 1];
    if (hy >= -10 && hy <= 10) this.f[F_HEAD_Y] = hy; // else keep the last sane height
    this.opts.ik.solve(input, this.ikPose);
    const toDb = this.f[F_TO_DB];
    const l = live.left.positions, r = live.right.positions;
    for (let i = 0; i < HAND_POS; i++) { this.query[i] = l[i] * toDb; this.query[HAND_POS + i] = r[i] * toDb; }
  }

  /** Per-hand k-NN on the full normalised feature, each hand independently (paper 3.1.3). */
  private search(): void {
    const P = this.params, live = this.featuriser.output;
    const toDb = this.f[F_TO_DB];
    let distSum = 0, distCount = 0;
    for (let h = 0; h < 2; h++) {
      this.matches[h] = 0;
      const win: HandWindow = h === 0 ? live.left : live.right;
      if (!live.ready || !win.tracked) continue;
      const hand = h === 0 ? this.db.left : this.db.right;
      const raw = this.raw;
      for (let i = 0; i < 81; i++) raw[i] = win.raw[i] * toDb;
      normaliseFeature(raw, hand.offset, hand.scale, this.norm);
      this.norm[81] = this.params.heightWeight * this.f[F_HEAD_Y] / this.f[F_USER_H];
      const index = h === 0 ? this.indexL : this.indexR;
      const n = index.query(this.norm, h === 0 ? P.kLeft : P.kRight, this.thresholdArg[0] as number, this.rows[h], this.dist[h]);
      this.matches[h] = n;
      for (let m = 0; m < n; m++) distSum += this.dist[h][m];
      distCount += n;
    }
    this.mw[MW_DIST] = distCount > 0 ? distSum / distCount : 0;
  }

  /** Turns every matched pose about the head's vertical axis to fit the input, blends and smooths. */
  private alignAndBlend(): void {
    const P = this.params;
    const nl = this.matches[0], nr = this.matches[1];
    const live = this.featuriser.output;
    const userYaw = Number.isFinite(live.yaw) ? live.yaw : 0;
    const yawFrame = this.db.meta.featureFrame === 'headYaw';
    const rot = this.rot;
    let speed = 0;
    for (let h = 0; h < 2; h++) {
      const n = this.matches[h];
      inverseDistanceWeights(this.dist[h], n, this.weights[h]);
      for (let m = 0; m < n; m++) {
        const w = this.rows[h][m];
        speed += this.weights[h][m] * this.windowSpeed[w] * this.f[F_USER_H] / this.subjectHeight[this.db.windowSubject[w]];
      }
      for (let m = 0; m < n; m++) {
        const w = this.rows[h][m];
        rot[0] = 0;
        if (P.align) {
          // Both hands' trajectories, or only the tracked hand's when the other has no window: its
          // held, stale positions would turn the body towards where that hand last was.
          if (nl > 0 && nr > 0) kovarYaw(this.query, 0, this.windowHands, w * 54, 18, this.c, P.alignCentred, rot, 0);
          else kovarYaw(this.query, h * HAND_POS, this.windowHands, w * 54 + h * HAND_POS, 9, this.c, P.alignCentred, rot, 0);
          rot[0] *= P.alignStrength;
        }
        if (yawFrame) {
          // Features live in each head's yaw frame: undo the database head's yaw, apply the user's.
          rot[0] += userYaw - this.windowYaw[w];
        }
        // Each subject's pose is scaled to the user's height by that subject's own height.
        rot[1] = this.f[F_USER_H] / this.subjectHeight[this.db.windowSubject[w]];
        const row = windowPoseRow(this.db, w);
        rotateYaw(this.db.poses, row * POSE_FLOATS, this.candidates[h], m * POSE_FLOATS, JOINT_COUNT, rot, 0);
        if (P.smooth && P.smoothPredict) {
          this.motionAhead(w, row);
          rotateYaw(this.ahead, 0, this.candidateMotion[h], m * POSE_FLOATS, JOINT_COUNT, rot, 0);
        }
      }
    }
    const mw = this.mw;
    if (nl + nr === 0) { mw[MW_WEIGHT] = 0; this.footLock.io[FL_WEIGHT_L] = 0; this.footLock.io[FL_WEIGHT_R] = 0; return; }
    this.f[F_SPEED] = nl > 0 && nr > 0 ? speed / 2 : speed;
    blendPoses(this.candidates[0], this.weights[0], nl, this.candidates[1], this.weights[1], nr, this.blended);
    this.blendContacts();
    mw[MW_SCALE] = P.smoothScale; mw[MW_MIN] = P.smoothMin; mw[MW_STEPS] = this.f[F_DT] * 90;
    matchWeight(mw);
    if (P.smooth && P.smoothPredict) {
      // Predict before correcting: the smoothed pose first moves as the previous frame's matches move
      // on in their own clips, then is pulled towards this frame's blend. A plain moving average holds
      // still between frames and so lags a fast motion; this one lags only where the database's motion
      // and the user's differ.
      const steps = this.f[F_DT] * 90;
      if (this.hasSmoothed) {
        // (The head's slot of the motion carries the clips' head step, not a joint's motion: see motionAhead.)
        const h = 3 * J.head;
        for (let i = 0; i < POSE_FLOATS; i++) if (i < h || i >= h + 3) this.smoothed[i] += this.motion[i] * steps;
        // The legs' motion includes the clips' own head motion (motionAhead); the user's is taken off here, and
        // so is the lasting part of the difference between the two (travel): a user running in place under
        // clips that run forward would otherwise have legs that drift ahead until the blend pulls them back.
        if (P.smoothLegsInWorld) {
          const a = 1 - Math.exp(-this.f[F_DT] / Math.max(P.smoothLegTravelSeconds, 1e-3)), d = this.travel;
          for (let c = 0; c < 3; c++) d[c] += a * (this.motion[h + c] * steps - this.headStep[c] - d[c]);
          for (let k = 0; k < WORLD_LEG_JOINTS.length; k++) {
            const i = 3 * WORLD_LEG_JOINTS[k];
            for (let c = 0; c < 3; c++) this.smoothed[i + c] -= this.headStep[c] + d[c];
          }
        }
      }
      blendPoses(this.candidateMotion[0], this.weights[0], nl, this.candidateMotion[1], this.weights[1], nr, this.motion);
    }
    if (!this.hasSmoothed || !P.smooth) { this.smoothed.set(this.blended); this.hasSmoothed = true; }
    else {
      const legs = P.smoothPredict && P.smoothLegsInWorld && P.smoothLegPull < 1;
      if (legs) for (let k = 0; k < WORLD_LEG_JOINTS.length; k++) for (let c = 0; c < 3; c++) this.legPrev[3 * k + c] = this.smoothed[3 * WORLD_LEG_JOINTS[k] + c];
      ewmaStep(this.smoothed, this.blended, mw, MW_STEP_WEIGHT);
      if (legs) {
        const w = Math.max(0, P.smoothLegPull) * mw[MW_STEP_WEIGHT];
        for (let k = 0; k < WORLD_LEG_JOINTS.length; k++) {
          for (let c = 0; c < 3; c++) {
            const i = 3 * WORLD_LEG_JOINTS[k] + c, prev = this.legPrev[3 * k + c];
            this.smoothed[i] = prev + w * (this.blended[i] - prev);
          }
        }
      }
    }
  }

  /**
   * The matched windows' foot contacts under the weights the legs are blended with (blend.ts: half from each
   * hand's normalised weights, or all from the one hand that has matches), into the foot lock's inputs.
   */
  private blendContacts(): void {
    const io = this.footLock.io, c = this.db.contacts;
    io[FL_WEIGHT_L] = 0; io[FL_WEIGHT_R] = 0;
    if (!c) return;
    const nl = this.matches[0], nr = this.matches[1];
    // A foot counts as planted when its ankle is, or (footContactToes) its toes are.
    const lm = this.params.footContactToes ? CONTACT_LEFT_FOOT | CONTACT_LEFT_TOES : CONTACT_LEFT_FOOT;
    const rm = this.params.footContactToes ? CONTACT_RIGHT_FOOT | CONTACT_RIGHT_TOES : CONTACT_RIGHT_FOOT;
    for (let h = 0; h < 2; h++) {
      const n = this.matches[h];
      const share = n > 0 ? (nl > 0 && nr > 0 ? 0.5 : 1) : 0;
      for (let m = 0; m < n; m++) {
        const bits = c[windowPoseRow(this.db, this.rows[h][m])], w = share * this.weights[h][m];
        if (bits & lm) io[FL_WEIGHT_L] += w;
        if (bits & rm) io[FL_WEIGHT_R] += w;
      }
    }
    const o = this.contactOverride;
    if (o) { io[FL_WEIGHT_L] = o[0]; io[FL_WEIGHT_R] = o[1]; }
  }

  /**
   * this.ahead = how window w's pose moves over the next 90 Hz frame in its own clip, at the window's
   * speed factor (a 1.5× window moves 1.5 frames on), in the database's axes; with smoothLegsInWorld the
   * legs' entries are their motion in the clip's world.
   */
  private motionAhead(w: number, row: number): void {
    const clip = this.db.meta.clips[this.db.windowClip[w]];
    // The clip's last row, counted from the window's own row (a mirrored window's rows follow the captured ones).
    const last = row + clip.frames - 1 - this.db.windowFrame[w];
    const t = Math.min(row + this.db.windowAug[w], last);
    const r0 = Math.floor(t), r1 = Math.min(r0 + 1, last), a = t - r0;
    const p = this.db.poses, o0 = r0 * POSE_FLOATS, o1 = r1 * POSE_FLOATS, o = row * POSE_FLOATS;
    for (let i = 0; i < POSE_FLOATS; i++) this.ahead[i] = p[o0 + i] + a * (p[o1 + i] - p[o0 + i]) - p[o + i];
    if (this.params.smoothLegsInWorld) {
      // Poses are head-relative: a leg's motion in the clip's world is its pose motion plus the clip head's.
      // The head joint of a head-relative pose does not move, so its slot carries the clip head's step itself.
      const hd = this.db.head;
      for (let c = 0; c < 3; c++) {
        const dh = hd[r0 * 7 + c] + a * (hd[r1 * 7 + c] - hd[r0 * 7 + c]) - hd[row * 7 + c];
        for (let k = 0; k < WORLD_LEG_JOINTS.length; k++) this.ahead[3 * WORLD_LEG_JOINTS[k] + c] += dh;
        this.ahead[3 * J.head + c] = dh;
      }
    }
  }

  /** Nothing close in the database: glide over to the IK pose, and back when matches return. */
  private updateFallback(): void {
    const f = this.f;
    const target = this.matches[0] + this.matches[1] > 0 ? 0 : 1;
    f[F_FALLBACK] += (target - f[F_FALLBACK]) * (1 - Math.exp(-f[F_DT] / Math.max(this.params.fallbackSeconds, 1e-3)));
    if (!this.hasSmoothed) f[F_FALLBACK] = 1;
    f[F_MIX] = this.params.strength * (1 - f[F_FALLBACK]);
    // An arm whose hand has no window (untracked, or nothing near) glides to the IK arm the same way.
    const a = 1 - Math.exp(-f[F_DT] / Math.max(this.params.fallbackSeconds, 1e-3));
    for (let h = 0; h < 2; h++) {
      const t = this.matches[h] > 0 ? 0 : 1;
      // Before the first blend the whole pose is the IK's anyway (fallback 1): start each arm where it belongs.
      f[F_ARM_IK + h] = this.hasSmoothed ? f[F_ARM_IK + h] + (t - f[F_ARM_IK + h]) * a : t;
    }
  }

  /** The user's body: the smoothed pose with exact bones, hung under the head, mixed with IK, hands pulled. */
  private compose(input: Float64Array, out: Float32Array): void {
    const s = this.f[F_MIX];
    if (!this.hasSmoothed || !(s > 0)) { out.set(this.ikPose); this.unpulled.set(out); this.footLock.reset(); return; }
    const nl = this.matches[0], nr = this.matches[1];
    out.set(this.smoothed);
    enforceBoneLengths(out, this.lengths, this.scratch);
    translateJointTo(out, J.head, this.ikPose, J.head);
    // An arm whose hand has no window of its own (untracked) relaxes to the IK solver's arm, hung on our
    // chest, gliding over fallbackSeconds: the tracked side keeps its accentuation.
    if (this.f[F_ARM_IK] > 1e-4) this.graftArm(out, LEFT_ARM, F_ARM_IK);
    if (this.f[F_ARM_IK + 1] > 1e-4) this.graftArm(out, RIGHT_ARM, F_ARM_IK + 1);
    let lengths = this.lengths;
    if (s < 1) {
      // Between the two avatars both the joints and the skeletons are interpolated, so s → 0 is the IK
      // avatar exactly (its own proportions), not the IK pose forced onto the database's bone lengths.
      for (let i = 0; i < POSE_FLOATS; i++) out[i] = this.ikPose[i] + s * (out[i] - this.ikPose[i]);
      for (let j = 1; j < JOINT_COUNT; j++) {
        const p = 3 * PARENTS[j];
        // (Math.hypot would allocate its arguments on every call.)
        const dx = this.ikPose[3 * j] - this.ikPose[p], dy = this.ikPose[3 * j + 1] - this.ikPose[p + 1], dz = this.ikPose[3 * j + 2] - this.ikPose[p + 2];
        const ik = Math.sqrt(dx * dx + dy * dy + dz * dz);
        this.mixedLengths[j] = ik + s * (this.lengths[j] - ik);
      }
      enforceBoneLengths(out, this.mixedLengths, this.scratch);
      translateJointTo(out, J.head, this.ikPose, J.head);
      lengths = this.mixedLengths;
    }
    this.unpulled.set(out);
    this.pullHands(out, input, lengths);
    if (this.params.floorContact) this.keepFeetAboveFloor(out, lengths);
    for (let i = 0; i < HINGES.length; i++) limitHingeAngle(out, HINGES[i][0], HINGES[i][1], HINGES[i][2], this.hingeLimit);
    if (this.db.contacts) this.lockFeet(out, lengths);
  }

  /** Holds planted feet where they landed (foot-lock.ts), with this frame's time step and head motion. */
  private lockFeet(out: Float32Array, lengths: Float64Array): void {
    const io = this.footLock.io, dt = this.f[F_DT];
    io[FL_DT] = dt;
    const hx = this.headStep[0], hz = this.headStep[2];
    io[FL_HEAD_SPEED] = Math.sqrt(hx * hx + hz * hz) / dt;
    io[FL_YAW] = this.featuriser.output.yaw;
    io[FL_STEP_WEIGHT] = this.mw[MW_STEP_WEIGHT];
    io[FL_MIX] = this.f[F_MIX];
    this.footLock.apply(out, lengths, this.params);
  }

  /** Whatever went wrong upstream, never hand a NaN to the renderer. */
  private guard(out: Float32Array): void {
    if (allFinite(out)) { this.lastGood.set(out); this.hasLastGood = true; return; }
    if (allFinite(this.ikPose)) out.set(this.ikPose);
    else if (this.hasLastGood) out.set(this.lastGood);
    else out.fill(0);
  }

  /** Moves the wrists (part of the way, handPull) onto the tracked hands and re-solves each arm. */
  private pullHands(pose: Float32Array, input: Float64Array, lengths: Float64Array): void {
    const pull = this.params.handPull;
    if (pull <= 0) return;
    for (let arm = 0; arm < 2; arm++) {
      const a = arm === 0 ? J.leftUpperArm : J.rightUpperArm;
      const b = arm === 0 ? J.leftLowerArm : J.rightLowerArm;
      const c = arm === 0 ? J.leftHand : J.rightHand;
      const pos = arm === 0 ? IN_LEFT_POS : IN_RIGHT_POS;
      const tracked = arm === 0 ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED;
      // An untracked hand's target is the IK pose's relaxed hand, not the stale controller; a hand found
      // again moves from there onto its controller as its arm comes back from the IK arm (F_ARM_IK), so
      // neither losing nor finding it jumps (the IK's own hand glides between relaxed and live).
      const fromIk = input[tracked] === 0;
      const src = fromIk ? this.ikPose : null;
      let tx = src ? src[3 * c] : input[pos], ty = src ? src[3 * c + 1] : input[pos + 1], tz = src ? src[3 * c + 2] : input[pos + 2];
      const relax = this.f[F_ARM_IK + arm];
      if (!fromIk && relax > 0) {
        const ik = this.ikPose;
        tx += relax * (ik[3 * c] - tx); ty += relax * (ik[3 * c + 1] - ty); tz += relax * (ik[3 * c + 2] - tz);
      }
      if (!Number.isFinite(tx) || !Number.isFinite(ty) || !Number.isFinite(tz)) continue;
      const gx = pose[3 * c] + pull * (tx - pose[3 * c]);
      const gy = pose[3 * c + 1] + pull * (ty - pose[3 * c + 1]);
      const gz = pose[3 * c + 2] + pull * (tz - pose[3 * c + 2]);
      // The blended elbow is the bend goal: the style of the arm survives the pull.
      this.limbArgs[0] = gx; this.limbArgs[1] = gy; this.limbArgs[2] = gz;
      this.solveLimb(pose, a, b, c, lengths);
    }
  }

  /**
   * A pose hung from the headset sinks its feet into the floor wherever the matched subject stood taller
   * than the user's head is high (a crouch matched by a standing pose). Each such leg is re-solved from the
   * hip to lift the foot's lowest point (ankle or toes) onto the floor, the knee as the bend goal, and the
   * toes follow the ankle.
   */
  private keepFeetAboveFloor(pose: Float32Array, lengths: Float64Array): void {
    for (let leg = 0; leg < 2; leg++) {
      const hip = leg === 0 ? J.leftUpperLeg : J.rightUpperLeg;
      const knee = leg === 0 ? J.leftLowerLeg : J.rightLowerLeg;
      const foot = leg === 0 ? J.leftFoot : J.rightFoot;
      const toes = leg === 0 ? J.leftToes : J.rightToes;
      const low = Math.min(pose[3 * foot + 1], pose[3 * toes + 1]);
      if (!(low < 0)) continue;
      const fx = pose[3 * foot], fy = pose[3 * foot + 1] - low, fz = pose[3 * foot + 2];
      this.limbArgs[0] = fx; this.limbArgs[1] = fy; this.limbArgs[2] = fz;
      this.solveLimb(pose, hip, knee, foot, lengths);
      // The toes keep their offset from the ankle wherever the ankle ended up.
      pose[3 * toes] += pose[3 * foot] - fx;
      pose[3 * toes + 1] += pose[3 * foot + 1] - (fy + low);
      pose[3 * toes + 2] += pose[3 * foot + 2] - fz;
    }
  }

  /**
   * Two-bone IK of root → mid → end onto the target the caller left in limbArgs[0…2], bending towards the
   * current mid joint. Reals travel in the array (ik/two-bone.ts twoBone), so nothing is boxed.
   */
  private solveLimb(pose: Float32Array, root: number, mid: number, end: number, lengths: Float64Array): void {
    const a = this.limbArgs;
    a[3] = pose[3 * mid] - pose[3 * root]; a[4] = pose[3 * mid + 1] - pose[3 * root + 1]; a[5] = pose[3 * mid + 2] - pose[3 * root + 2];
    a[6] = lengths[mid]; a[7] = lengths[end];
    twoBone(pose, root, mid, end, a, 0);
  }

  /** Moves an arm's joints the fraction f[slot] of the way to the IK arm, hung on this pose's chest. */
  private graftArm(pose: Float32Array, arm: readonly number[], slot: number): void {
    const ch = 3 * J.chest, w = this.f[slot];
    for (let i = 0; i < arm.length; i++) {
      const j = arm[i];
      for (let a = 0; a < 3; a++) {
        const o = 3 * j + a;
        pose[o] += w * (this.ikPose[o] - this.ikPose[ch + a] + pose[ch + a] - pose[o]);
      }
    }
  }
}

/** Head-relative hand positions (dims 0–26 of each hand's feature) of every window, de-normalised. */
function denormalisedHandPositions(db: MotionDatabase): Float32Array {
  const n = db.windows, d = db.left.dims;
  const out = new Float32Array(n * 54);
  for (let w = 0; w < n; w++) {
    for (let h = 0; h < 2; h++) {
      const f = h === 0 ? db.left : db.right;
      for (let i = 0; i < HAND_POS; i++) out[w * 54 + h * HAND_POS + i] = f.features[w * d + i] * f.scale[i] + f.offset[i];
    }
  }
  return out;
}

/**
 * Per window, its clip's horizontal head speed around the window's last frame (m/s, the capture's scale):
 * the head's travel over up to SPEED_SPAN source frames each side, within the clip, at the window's speed
 * factor. A mirrored window's rows are the mirrored clip's, so it gets the same speed.
 */
function windowTravelSpeeds(db: MotionDatabase): Float32Array {
  const out = new Float32Array(db.windows), hd = db.head;
  for (let w = 0; w < db.windows; w++) {
    const row = windowPoseRow(db, w), frame = db.windowFrame[w];
    const clipFrames = db.meta.clips[db.windowClip[w]].frames;
    const a = row - Math.min(SPEED_SPAN, frame), b = row + Math.min(SPEED_SPAN, clipFrames - 1 - frame);
    if (b <= a) continue;
    const dx = hd[b * 7] - hd[a * 7], dz = hd[b * 7 + 2] - hd[a * 7 + 2];
    out[w] = (Math.sqrt(dx * dx + dz * dz) * db.meta.sampleRate * db.windowAug[w]) / (b - a);
  }
  return out;
}

function allFinite(a: Float32Array): boolean {
  for (let i = 0; i < a.length; i++) if (!Number.isFinite(a[i])) return false;
  return true;
}
const clamp01 = (x: number) => (x > 0 ? (x < 1 ? x : 1) : 0);
const clampInt = (x: number, lo: number, hi: number) => (Number.isFinite(x) ? Math.min(hi, Math.max(lo, Math.round(x))) : lo);
