// The clip of a recording: its stream frames decoded at the video's frame times (sample.ts) and rendered
// (clip.ts). The one path the desktop replay's "Render video" and `npm run video` (video.html) share.
import { decodeFrame } from '../stream/format.ts';
import { createStreamFrame, FrameFlag } from '../stream/frame.ts';
import type { Timeline } from '../recording/timeline.ts';
import { renderClipWebm, type ClipFrames, type ClipOptions } from './clip.ts';
import { sampleClip, type SampleOptions } from './sample.ts';

/** The poses of the clip, one per video frame; CoolMoves is absent (NaN) where the recording did not show it. */
export function recordingFrames(timeline: Timeline, o: SampleOptions): ClipFrames {
  const f = createStreamFrame();
  return sampleClip(timeline, (i) => {
    decodeFrame(timeline.frames[i].bytes, f);
    return { coolmoves: f.flags & FrameFlag.CoolMovesShown ? f.coolmoves : null, ik: f.ik };
  }, o);
}

export function recordingClip(timeline: Timeline, sample: SampleOptions, clip: ClipOptions = {}): Promise<Uint8Array> {
  return renderClipWebm(recordingFrames(timeline, sample), clip);
}
