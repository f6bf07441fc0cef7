// Page entry (index.html). Reads the URL switches, installs the emulator first when asked (it must
// own navigator.xr before three.js looks at it), builds the core and runs the page mode the URL picks,
// then publishes the test hooks.
//   ?emulate=1    an emulated Meta Quest 3 (IWER) with keyboard/mouse control, so Enter VR works here
//   ?spectator=CODE  third-person view of the headset streaming to the relay's room CODE (any device of the network)
//   ?spectator=1  the same for another tab of this browser, with a list of the relay's live rooms
//   ?replay=ID    a recording of this browser played back (the Recordings list opens it)
//   ?db=NAME      start with that database (default: boxing)
//   ?fps=N        ask the headset for N Hz when it offers it (default: 90, the databases' rate)
//   ?aa=0         no antialiasing (software-rendered test browsers)
//   ?console=CODE the experimenter's study console for that relay room (docs/study.md)
//   ?vrm=URL      load that VRM avatar (CORS needed for another origin; the last user VRM is kept in IndexedDB)
//   ?study=1      study mode (docs/study.md): &config=URL (else the one made active on study.html), &participant=N
import { Core } from './core/core.ts';
import { PlayMode } from './modes/play.ts';
import { SpectateMode } from './modes/spectate.ts';
import { StudyMode } from './modes/study.ts';
import { ConsoleMode } from './modes/console.ts';
import { ReplayMode } from './modes/replay.ts';
import { RecordingsList } from './record/list-ui.ts';
import { recordingHooks } from './record/hooks.ts';
import type { EmulatorDriver } from './emulate.ts';
import { normaliseCode } from '../relay/protocol.ts';
import { BodyControls } from './bodies/body-controls.ts';

const params = new URLSearchParams(location.search);
const flag = (name: string): boolean => ['1', 'true', 'yes'].includes((params.get(name) ?? '').toLowerCase());
const $ = <T extends HTMLElement>(id: string): T | null => document.getElementById(id) as T | null;

async function main(): Promise<void> {
  let emulator: EmulatorDriver | null = null;
  const spectatorParam = params.get('spectator');
  const consoleCode = normaliseCode(params.get('console'));
  const spectatorCode = normaliseCode(spectatorParam) ?? consoleCode;
  const spectator = flag('spectator') || !!spectatorCode;
  if (flag('emulate') && !spectator) {
    const { installEmulator, EmulatorDriver, EMULATOR_HELP } = await import('./emulate.ts');
    const device = installEmulator();
    emulator = new EmulatorDriver(device);
    const help = $('emulator-help');
    if (help) { help.hidden = false; help.textContent = EMULATOR_HELP; }
    (window as unknown as { __iwerDevice: unknown }).__iwerDevice = device;
  }
  document.body.classList.toggle('spectator', spectator);
  const core = new Core($('app')!,
    { enterVr: $<HTMLButtonElement>('enter-vr'), status: $('status'), debug: $('debug'), licence: $('licence') },
    { antialias: params.get('aa') !== '0', xr: !spectator });
  const replayId = spectator ? null : params.get('replay');
  const replay = replayId ? new ReplayMode(core, replayId) : null;
  const play = spectator || replay ? null : new PlayMode(core, { emulator, fps: Number(params.get('fps') ?? 0) || 0, db: params.get('db') });
  const participant = params.get('participant');
  const study = play && flag('study')
    ? new StudyMode(core, play, { configUrl: params.get('config'), participant: participant === null ? null : Number(participant) })
    : null;
  const consoleMode = consoleCode ? new ConsoleMode(core, consoleCode) : null;
  const spectate = spectator && !consoleMode ? new SpectateMode(core, spectatorCode) : null;
  const mode = study ?? play ?? consoleMode ?? replay ?? spectate!;
  // Bodies: the panel's Skeleton / Body / VRM row, the VRM picker, drag-and-drop and ?vrm=URL (play only).
  const bodies = play ? new BodyControls(play, core.avatars, core.messages,
    { credit: $('avatar-credit'), picker: $<HTMLInputElement>('vrm-file'), dropTarget: document.body }, () => core.renderMs) : null;
  $('vrm-pick')?.toggleAttribute('hidden', !bodies);
  // The recordings list, from a link on the page (not in the headset: it is a desktop page's table).
  const list = new RecordingsList();
  const link = document.createElement('a');
  link.href = '#recordings'; link.id = 'recordings-link'; link.textContent = 'recordings';
  link.addEventListener('click', (e) => { e.preventDefault(); void list.toggle(); });
  $('hud')?.querySelector('p:last-of-type')?.append(' · ', link);
  // Test hooks: the live state object and read-only views, plus the two recovery hooks.
  (window as unknown as { __coolmoves: unknown }).__coolmoves = {
    state: core.state,
    snapshot: () => core.snapshot(),
    panelItems: () => core.stage.panelItems(),
    panelPoint: (id: string, u: number) => core.stage.panelPoint(id, u),
    mirrorRects: () => core.stage.mirrorRects(),
    crashWorker: () => play?.crashWorker(),
    killWorker: () => play?.killWorker(),
    study: () => study?.describe().study ?? null,
    studyDataFile: () => study?.dataFile() ?? null,
    console: () => consoleMode?.describe().console ?? null,
    consoleDataFile: () => consoleMode?.dataFile() ?? null,
    body: () => bodies?.describe() ?? null,
    recording: recordingHooks({ control: play?.recording ?? spectate?.recording ?? null, replay, list }),
    determinismProbe: (url: string, clip: number, frames: number) => import('./determinism-probe.ts').then((m) => m.determinismProbe(url, clip, frames)),
  };
  void bodies?.start(params.get('vrm'));
  await core.run(mode);
}

main().catch((e) => {
  console.error(e);
  const st = $('status');
  if (st) st.textContent = `Could not start: ${(e as Error).message}`;
});
