// video.html: renders a recording's crowd-study clip. By hand (pick a file, Render, a download), or from
// `npm run video` through window.__coolmovesVideo.renderBase64 (headless Chromium; bytes as base64).
import { decodeRecording } from '../recording/container.ts';
import { buildTimeline } from '../recording/timeline.ts';
import { fromBase64, toBase64 } from '../recording/base64.ts';
import { recordingFrames } from './from-recording.ts';
import { renderClipWebm, type ClipOptions } from './clip.ts';
import { downloadBytes } from '../app/record/list-ui.ts';

export interface VideoRequest extends Omit<ClipOptions, 'onFrame'> { fps: 30 | 60; from?: number; to?: number }

async function render(bytes: Uint8Array, o: VideoRequest, onFrame?: (i: number, n: number) => void) {
  const timeline = buildTimeline(decodeRecording(bytes).records);
  const from = Math.max(timeline.start, o.from ?? timeline.start), to = Math.min(timeline.end, o.to ?? timeline.end);
  const frames = recordingFrames(timeline, { fps: o.fps, from, to });
  const webm = await renderClipWebm(frames, { ...o, onFrame });
  return { webm, frames: frames.count, from, to };
}

(window as unknown as { __coolmovesVideo: unknown }).__coolmovesVideo = {
  renderBase64: async (b64: string, o: VideoRequest) => {
    const r = await render(fromBase64(b64), o);
    return { ...r, webm: toBase64(r.webm) };
  },
};

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
$('go').addEventListener('click', async () => {
  const file = $<HTMLInputElement>('file').files?.[0], status = $('status');
  if (!file) { status.textContent = 'Pick a recording first.'; return; }
  try {
    const r = await render(new Uint8Array(await file.arrayBuffer()), {
      fps: $<HTMLSelectElement>('fps').value === '60' ? 60 : 30,
      coolmovesSide: $<HTMLSelectElement>('side').value === 'right' ? 'right' : 'left',
      labels: $<HTMLInputElement>('labels').checked ? { left: 'A', right: 'B' } : null,
    }, (i, n) => { status.textContent = `frame ${i + 1} / ${n}`; });
    downloadBytes(r.webm, file.name.replace(/\.cmrec$/, '') + '.webm', 'video/webm');
    status.textContent = `${r.frames} frames (${r.from.toFixed(2)}–${r.to.toFixed(2)} s), ${(r.webm.length / 1e6).toFixed(2)} MB`;
  } catch (e) { status.textContent = `Failed: ${(e as Error).message}`; }
});
