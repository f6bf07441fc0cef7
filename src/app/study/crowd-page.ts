// crowd.html?config=URL&worker=N: the crowd study (paper 4.2). Each worker sees exactly one clip, chosen
// from the worker number so that every activity gets the same number of workers (counterbalance.ts
// crowdClipFor); the four questions are answered A (left) or B (right). Answers go through the same
// runner and IndexedDB log as the headset's, and the worker can download their file for the organiser.
import { fetchConfig, download } from './active-config.ts';
import { IdbStudyStore } from './idb-store.ts';
import { StudyRunner } from '../../study/runner.ts';
import { configHash, participantId } from '../../study/config.ts';
import { PREFERENCE_QUESTIONS } from '../../study/questionnaire.ts';
import { makeDataFile } from '../../study/export.ts';
import { APP_VERSION } from '../../study/version.ts';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const params = new URLSearchParams(location.search);

async function main(): Promise<void> {
  const url = params.get('config');
  const w = Number(params.get('worker'));
  if (!url) throw new Error('this page needs ?config=URL (the crowd study configuration) and ?worker=N');
  if (!params.has('worker') || !Number.isInteger(w) || w < 0) throw new Error('this page needs ?worker=N, the worker number (0, 1, 2, …) given by the organiser');
  const config = await fetchConfig(url);
  if (config.protocol !== 'crowd') throw new Error(`the configuration is for the ${config.protocol} protocol, not crowd`);
  const store = await IdbStudyStore.open();
  const participant = participantId(config, w);
  await store.rememberParticipant({ participant, participantIndex: w, config, appVersion: APP_VERSION, started: new Date().toISOString() });
  const t0 = performance.now();
  const runner = await StudyRunner.open({
    config, participantIndex: w, store, appVersion: APP_VERSION, session: `${Date.now().toString(36)}`,
    clock: { wall: () => new Date().toISOString(), now: () => performance.now() - t0 },
  });
  const clipStep = runner.plan.find((s) => s.kind === 'clip')!;
  const video = $<HTMLVideoElement>('clip');
  video.src = new URL(clipStep.clip!.url, new URL(url, location.href)).href;
  video.onerror = () => { $('status').className = 'error'; $('status').textContent = `The video ${clipStep.clip!.url} could not be played; please tell the organiser.`; };
  const qs = $('questions');
  const buttons = new Map<string, HTMLButtonElement[]>();
  for (const q of PREFERENCE_QUESTIONS) {
    const div = document.createElement('div'); div.className = 'q';
    div.innerHTML = `<div>${q.text}</div>`;
    const bs = (['A', 'B'] as const).map((x) => {
      const b = document.createElement('button'); b.textContent = x; b.dataset.answer = `${q.id}:${x}`; b.disabled = true;
      b.onclick = async () => { await runner.answer(q.id, x); render(); };
      div.append(b); return b;
    });
    buttons.set(q.id, bs); qs.append(div);
  }
  const render = () => {
    const s = runner.step;
    const onQuestions = s.kind === 'questionnaire';
    const m = runner.state.answers.get(s.index);
    for (const [id, bs] of buttons) for (const b of bs) { b.disabled = !onQuestions; b.classList.toggle('chosen', m?.get(id) === b.textContent); }
    $<HTMLButtonElement>('submit').disabled = !(onQuestions && runner.canContinue());
    if (runner.done) {
      qs.hidden = true; $('submit').hidden = true; video.pause();
      const done = $('done'); done.hidden = false;
      done.innerHTML = `Thank you! Your completion code is <b id="code">${participant}-${configHash(config).slice(0, 6)}</b>. <button id="save">Download my answers</button>`;
      $('save').onclick = async () => download(`${participant}.json`, JSON.stringify(makeDataFile(config, w, participant, APP_VERSION, await runner.events()), null, 1) + '\n');
    }
    (window as unknown as { __crowd: unknown }).__crowd = { participant, clip: clipStep.clip!.id, activity: clipStep.activity, step: runner.step.kind, answers: m ? Object.fromEntries(m) : {} };
  };
  // The questions open once the clip has been watched to its end (a reload past that point keeps them open).
  video.onended = async () => { if (runner.step.kind === 'clip') { await runner.continue(); render(); } };
  $('submit').onclick = async () => { if (await runner.continue()) render(); };
  render();
}

main().catch((e) => { $('status').className = 'error'; $('status').textContent = (e as Error).message; (window as unknown as { __crowd: unknown }).__crowd = { error: (e as Error).message }; });
