// A participant's study as a fixed list of steps, derived from the configuration and the participant's
// number alone (counterbalance.ts), so the headset, the experimenter's console and the analysis all agree
// on what step 7 was without ever storing the plan.
import { activityOrder, conditionOrder, coolMovesSide, crowdClipFor, type Side } from './counterbalance.ts';
import type { CrowdClip, StudyConfig } from './config.ts';

export type StepKind = 'instructions' | 'familiarise' | 'block' | 'questionnaire' | 'break' | 'clip' | 'done';
export type Condition = 'coolmoves' | 'ik' | 'both';

export interface Step {
  index: number;
  /** Stable, human-readable label used in exports ("block 2: boxing"). */
  label: string;
  kind: StepKind;
  activity: string | null;
  /** For first-person blocks the one avatar shown; 'both' for third-person blocks and their questions. */
  condition: Condition;
  /** Third person: which side the CoolMoves avatar stands on (A is always the left avatar, B the right). */
  coolmovesSide: Side | null;
  /** Timed steps: their length; 0 for untimed steps. */
  seconds: number;
  questions: 'preference' | 'embodiment' | null;
  clip: CrowdClip | null;
}

function step(s: Omit<Step, 'index'>, list: Step[]): void { list.push({ ...s, index: list.length }); }

/** The steps of participant number `p` (0-based within the configuration's numbering). */
export function buildPlan(c: StudyConfig, p: number): Step[] {
  const list: Step[] = [];
  const none = { activity: null, condition: 'both' as Condition, coolmovesSide: null, seconds: 0, questions: null, clip: null };
  // The crowd page's own text is its instructions; in the headset they are a step of their own.
  if (c.protocol !== 'crowd') step({ ...none, label: 'instructions', kind: 'instructions' }, list);
  if (c.protocol === 'agency') {
    const order = activityOrder(c.order, c.activities.length, p, c.seed);
    order.forEach((ai, pos) => {
      const activity = c.activities[ai];
      const side: Side = c.sides === 'fixed' ? 'left' : coolMovesSide(c.order, c.activities.length, p, pos);
      const base = { activity, condition: 'both' as Condition, coolmovesSide: side, clip: null };
      if (c.familiariseSeconds > 0) step({ ...base, label: `familiarise ${pos + 1}: ${activity}`, kind: 'familiarise', seconds: c.familiariseSeconds, questions: null }, list);
      step({ ...base, label: `block ${pos + 1}: ${activity}`, kind: 'block', seconds: c.blockSeconds, questions: null }, list);
      step({ ...base, label: `questions ${pos + 1}: ${activity}`, kind: 'questionnaire', seconds: 0, questions: 'preference' }, list);
    });
  } else if (c.protocol === 'embodiment') {
    const conds = conditionOrder(p);
    conds.forEach((cond, i) => {
      const base = { activity: c.embodimentActivity, condition: cond, coolmovesSide: null, clip: null };
      step({ ...base, label: `block ${i + 1}`, kind: 'block', seconds: c.blockSeconds, questions: null }, list);
      step({ ...base, label: `questions ${i + 1}`, kind: 'questionnaire', seconds: 0, questions: 'embodiment' }, list);
      if (i === 0 && c.breakSeconds > 0) step({ ...none, label: 'break', kind: 'break', seconds: c.breakSeconds }, list);
    });
  } else {
    const clip = crowdClipFor(c.clips, p);
    const base = { activity: clip.activity, condition: 'both' as Condition, coolmovesSide: clip.coolmovesSide, clip };
    step({ ...base, label: `clip ${clip.id}`, kind: 'clip', seconds: 0, questions: null }, list);
    step({ ...base, label: `questions: ${clip.activity}`, kind: 'questionnaire', seconds: 0, questions: 'preference' }, list);
  }
  step({ ...none, label: 'done', kind: 'done' }, list);
  return list;
}

/** Which condition the participant chose when answering "A" (left avatar) or "B" (right avatar). */
export function chosenCondition(s: Step, label: 'A' | 'B'): 'coolmoves' | 'ik' {
  const left = s.coolmovesSide === 'left' ? 'coolmoves' : 'ik';
  const right = left === 'coolmoves' ? 'ik' : 'coolmoves';
  return label === 'A' ? left : right;
}
