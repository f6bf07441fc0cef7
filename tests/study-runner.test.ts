// The runner: the flow a participant is allowed, and resumption from the log alone after a crash.
import { describe, expect, it } from 'vitest';
import { defaultConfig, parseStudyConfig } from '../src/study/config.ts';
import { MemoryStudyStore, StudyRunner } from '../src/study/runner.ts';
import { EMBODIMENT_ITEM_IDS } from '../src/study/questionnaire.ts';
import { answerRows, makeDataFile } from '../src/study/export.ts';

function clockAt(ms: { t: number }) {
  return { wall: () => new Date(Date.UTC(2026, 11, 18) + ms.t).toISOString(), now: () => ms.t };
}
const embodiment = parseStudyConfig({ ...defaultConfig('embodiment'), blockSeconds: 5, breakSeconds: 2 });

describe('StudyRunner', () => {
  it('continue is refused until the block has run out or the questionnaire is complete', async () => {
    const ms = { t: 0 };
    const store = new MemoryStudyStore();
    const r = await StudyRunner.open({ config: embodiment, participantIndex: 0, store, clock: clockAt(ms), appVersion: 't', session: 'a' });
    expect(r.step.kind).toBe('instructions');
    expect(await r.continue()).toBe(true);
    expect(r.step.kind).toBe('block');
    expect(r.step.condition).toBe('coolmoves');
    expect(await r.continue()).toBe(false);           // not started
    await r.startBlock();
    ms.t += 4000;
    expect(r.remaining()).toBeCloseTo(1, 6);
    expect(await r.continue()).toBe(false);           // still running
    ms.t += 1000;
    expect(await r.continue()).toBe(true);
    expect(r.step.kind).toBe('questionnaire');
    for (const id of EMBODIMENT_ITEM_IDS.slice(0, 15)) await r.answer(id, 1);
    expect(await r.continue()).toBe(false);           // one item missing
    await expect(r.answer('9Z', 1)).rejects.toThrow(/no item/);
    await r.answer('5B', -1);
    expect(await r.continue()).toBe(true);
    expect(r.step.kind).toBe('break');
  });

  it('a reload mid-block restarts the block (marked), a reload mid-questionnaire keeps every answer once', async () => {
    const ms = { t: 0 };
    const store = new MemoryStudyStore();
    let r = await StudyRunner.open({ config: embodiment, participantIndex: 1, store, clock: clockAt(ms), appVersion: 't', session: 'a' });
    await r.continue();
    expect(r.step.condition).toBe('ik');               // participant 1 starts with IK
    await r.startBlock();
    ms.t += 3000;
    // Crash: a new page (new session, its clock restarts) opens the same participant from the store.
    ms.t = 0;
    r = await StudyRunner.open({ config: embodiment, participantIndex: 1, store, clock: clockAt(ms), appVersion: 't', session: 'b' });
    expect(r.step.kind).toBe('block');
    expect(r.state.blockOpen).toBe(false);
    expect(r.state.interrupted.has(r.step.index)).toBe(true);
    expect(r.remaining()).toBe(5);
    await r.startBlock(); ms.t += 5000; expect(await r.continue()).toBe(true);
    for (const id of EMBODIMENT_ITEM_IDS.slice(0, 7)) await r.answer(id, 2);
    r = await StudyRunner.open({ config: embodiment, participantIndex: 1, store, clock: clockAt(ms), appVersion: 't', session: 'c' });
    expect(r.step.kind).toBe('questionnaire');
    expect(r.state.answers.get(r.step.index)?.size).toBe(7);
    for (const id of EMBODIMENT_ITEM_IDS.slice(7)) await r.answer(id, 0);
    expect(await r.continue()).toBe(true);
    const rows = answerRows(makeDataFile(embodiment, 1, r.participant, 't', await r.events()));
    expect(rows.length).toBe(16);
    expect(rows.every((x) => x.condition === 'ik')).toBe(true);
    const types = (await r.events()).map((e) => e.type);
    expect(types.filter((t) => t === 'block-interrupted').length).toBe(1);
    // Sequence numbers keep growing across the three sessions: nothing was overwritten.
    const seqs = (await r.events()).map((e) => e.seq);
    expect(seqs).toEqual([...seqs.keys()]);
  });

  it('pause blocks continue; skip moves on and is logged', async () => {
    const ms = { t: 0 };
    const r = await StudyRunner.open({ config: embodiment, participantIndex: 0, store: new MemoryStudyStore(), clock: clockAt(ms), appVersion: 't', session: 'a' });
    await r.pause('participant asked');
    expect(await r.continue()).toBe(false);
    await r.resume();
    await r.skip('experimenter');
    expect(r.step.kind).toBe('block');
    await r.annotate('cable caught');
    expect((await r.events()).some((e) => e.type === 'annotation' && e.note === 'cable caught')).toBe(true);
  });
});
