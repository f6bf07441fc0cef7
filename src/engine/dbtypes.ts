// In-memory shape of a loaded motion database (docs/motiondb-format.md). Produced by motiondb.ts,
// consumed by the search backends, the accentuation pipeline, the evaluation and the app.

export interface FeatureGroup { name: string; start: number; length: number }

export interface SubjectMeta { id: string; height: number; skeleton: string }

export interface ClipMeta {
  name: string;
  trial: string;
  subject: number;
  source: string;
  firstSourceFrame: number;
  sourceFrames: number;
  frames: number;
  poseOffset: number;
  correlation: number;
}

export interface MotionDbMeta {
  format: 'cmdb';
  version: number;
  name: string;
  kind: 'activity' | 'style';
  activity: string;
  style: string | null;
  licence: string;
  attribution?: string;
  sources: string[];
  sampleRate: number;
  windowSize: number;
  strideFrames: number;
  featureFrame: 'head' | 'headYaw';
  featureDims: number;
  pcaDims: number;
  groups: FeatureGroup[];
  groupWeights: number[];
  augmentation: number[];
  joints: string[];
  parents: number[];
  subjects: SubjectMeta[];
  clips: ClipMeta[];
  frames: number;
  /** Windows stored in the file (MotionDatabase.windows also counts derived ones). */
  windows: number;
  /** The reader adds a left–right mirrored copy of every window (mirror.ts). */
  mirrorWindows?: boolean;
  [extra: string]: unknown;
}

/** One hand's searchable features. All arrays are row-major float32. */
export interface HandFeatures {
  /** Rows (windows). */
  n: number;
  /** Dimensions of a full feature row (81). */
  dims: number;
  /** n × dims normalised features. */
  features: Float32Array;
  /** Normalisation: f_norm = (f_raw − offset) / scale, per dimension. */
  offset: Float32Array;
  scale: Float32Array;
  /** PCA of the normalised features: projected = (f − pcaMean) · pcaComponentsᵀ. */
  pcaDims: number;
  pcaMean: Float32Array;
  /** pcaDims × dims, rows orthonormal. */
  pcaComponents: Float32Array;
  /** n × pcaDims. */
  projected: Float32Array;
}

export interface MotionDatabase {
  meta: MotionDbMeta;
  /** Searchable windows: the stored ones, then any derived at load (mirrored copies). */
  windows: number;
  frames: number;
  left: HandFeatures;
  right: HandFeatures;
  /** Per window: subject index, clip index, last frame within the clip, speed factor. */
  windowSubject: Int32Array;
  windowClip: Int32Array;
  windowFrame: Int32Array;
  windowAug: Float32Array;
  /** Per window: the row of its pose in `poses` and `head` (its clip's poseOffset + frame for a captured window). */
  windowRow: Int32Array;
  /**
   * frames × 63 head-relative joint positions, all clips concatenated (clip c starts at clips[c].poseOffset);
   * derived windows' poses (mirror.ts) may follow the captured frames.
   */
  poses: Float32Array;
  /** frames × 7 head world position and orientation (x, y, z, qx, qy, qz, qw). */
  head: Float32Array;
  /**
   * Per pose row (same rows as `head`): the foot-contact bits of the CONT section (CONTACT_BIT_*), or null when
   * the file has no contact labels (the engine's foot lock then stays off).
   */
  contacts: Uint8Array | null;
}

/** Bits of a `contacts` entry (docs/motiondb-format.md, CONT): the ankle and toes of each foot planted. */
export const CONTACT_LEFT_FOOT = 1, CONTACT_LEFT_TOES = 2, CONTACT_RIGHT_FOOT = 4, CONTACT_RIGHT_TOES = 8;
export const CONTACT_MASK = 15;
/** META.contacts.version this reader knows. */
export const CONTACT_VERSION = 1;

/** Index of a window's pose row in `poses` (multiply by 63 for the float offset). */
export function windowPoseRow(db: MotionDatabase, w: number): number {
  return db.windowRow[w];
}
