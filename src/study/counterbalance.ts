// Counterbalancing for the studies: a balanced Latin square (Williams design) for the activity order,
// sides of the two avatars alternated across positions and participants, and the embodiment study's
// condition order alternating by participant (paper 4.4.2). Pure and deterministic: the same participant
// number always gets the same plan, so a reload or a second device derives the identical order.
import { makeRng } from '../engine/search/synthetic.ts';

/**
 * Rows of a Williams balanced Latin square over n treatments: every treatment appears once in every
 * position per n rows, and every ordered pair of neighbours appears equally often. For odd n the square
 * alone cannot balance the neighbours, so its mirror rows are appended (2n rows).
 */
export function balancedLatinSquare(n: number): number[][] {
  if (!Number.isInteger(n) || n < 1) throw new RangeError(`balancedLatinSquare needs a positive integer, got ${n}`);
  // First row 0, 1, n−1, 2, n−2, …; row r adds r modulo n.
  const first: number[] = [];
  for (let j = 0, lo = 1, hi = n - 1; j < n; j++) {
    if (j === 0) first.push(0);
    else if (j % 2 === 1) first.push(lo++);
    else first.push(hi--);
  }
  const rows: number[][] = [];
  for (let r = 0; r < n; r++) rows.push(first.map((v) => (v + r) % n));
  if (n % 2 === 1) for (let r = 0; r < n; r++) rows.push([...rows[r]].reverse());
  return rows;
}

/** A small seeded PRNG (mulberry32, the engine's own) so that a "random" order is reproducible from the participant number. */
export const mulberry32 = makeRng;

export type OrderScheme = 'latin-square' | 'random' | 'fixed';
export type Side = 'left' | 'right';

/** How many participants one full turn of the scheme takes (orders × both side assignments). */
export function schemeSize(scheme: OrderScheme, nActivities: number): number {
  if (scheme === 'latin-square') return balancedLatinSquare(nActivities).length * 2;
  return 2;
}

/** The activity order (indices into the configured list) of participant p (0-based). */
export function activityOrder(scheme: OrderScheme, nActivities: number, p: number, seed = 1): number[] {
  if (scheme === 'fixed') return Array.from({ length: nActivities }, (_, i) => i);
  if (scheme === 'latin-square') {
    const rows = balancedLatinSquare(nActivities);
    return [...rows[p % rows.length]];
  }
  const rnd = mulberry32((seed * 0x9e3779b1 + p * 0x85ebca6b) >>> 0);
  const order = Array.from({ length: nActivities }, (_, i) => i);
  for (let i = order.length - 1; i > 0; i--) {
    const j = Math.floor(rnd() * (i + 1));
    [order[i], order[j]] = [order[j], order[i]];
  }
  return order;
}

/**
 * The side the CoolMoves avatar stands on for participant p at position i of their order. Sides
 * alternate along the order, and the whole pattern flips every full turn of the order scheme, so over any
 * multiple of schemeSize() participants every activity has CoolMoves on each side equally often.
 */
export function coolMovesSide(scheme: OrderScheme, nActivities: number, p: number, position: number): Side {
  const turn = scheme === 'latin-square' ? balancedLatinSquare(nActivities).length : 1;
  const flip = Math.floor(p / turn) % 2;
  return (position + flip) % 2 === 0 ? 'left' : 'right';
}

/** Embodiment (4.4.2): "the order between CoolMoves and IK was alternated for every other participant". */
export function conditionOrder(p: number): ['coolmoves', 'ik'] | ['ik', 'coolmoves'] {
  return p % 2 === 0 ? ['coolmoves', 'ik'] : ['ik', 'coolmoves'];
}

/**
 * The crowd study's clip for worker number w (0-based): activities in turn, then the clips of that activity
 * in turn, so that any w consecutive workers are spread over the activities as evenly as possible and each
 * activity gets the same number of workers over a multiple of the activity count. Stateless, so a static
 * page assigns correctly without a server counting workers.
 */
export function crowdClipFor<C extends { activity: string }>(clips: readonly C[], w: number): C {
  if (!clips.length) throw new Error('the crowd configuration has no clips');
  if (!Number.isInteger(w) || w < 0) throw new RangeError(`worker number must be a non-negative integer, got ${w}`);
  const activities = [...new Set(clips.map((c) => c.activity))];
  const activity = activities[w % activities.length];
  const ofActivity = clips.filter((c) => c.activity === activity);
  return ofActivity[Math.floor(w / activities.length) % ofActivity.length];
}
