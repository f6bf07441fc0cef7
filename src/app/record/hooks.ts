// Test hooks for recording and replay (window.__coolmoves.recording): the e2e suite drives the same
// controls a user does and reads the stored recordings through the same store.
import { recordingStore, type RecordingControl } from './control.ts';
import type { ReplayMode } from '../modes/replay.ts';
import type { RecordingsList } from './list-ui.ts';
import { toBase64 } from '../../recording/base64.ts';


export function recordingHooks(o: { control: RecordingControl | null; replay: ReplayMode | null; list: RecordingsList }) {
  return {
    /** The recorder's live numbers (null when not recording). */
    status: () => {
      const r = o.control?.recorder;
      return r ? { id: r.row.id, frames: r.frames, seconds: r.seconds, committed: r.committed, error: r.lastError } : null;
    },
    /** The same as pressing Record / Stop. */
    toggle: () => o.control?.toggle(),
    /** Resolves when the last stopped recording is completely stored. */
    stopped: () => o.control?.stopped,
    list: async () => (await recordingStore()).list(),
    exportBase64: async (id: string) => toBase64(await (await recordingStore()).exportFile(id)),
    refreshList: () => o.list.refresh(),
    /** Replay: show frame i, paused; the frame index whose input time is t. */
    seekFrame: (i: number) => o.replay?.replay?.seekFrame(i),
    findInputTime: (t: number) => o.replay?.findInputTime(t) ?? -1,
    renderVideo: async (opts: { fps: 30 | 60; coolmovesSide: 'left' | 'right'; labels: boolean; from?: number; to?: number }) =>
      toBase64(await o.replay!.renderVideo(opts)),
  };
}
