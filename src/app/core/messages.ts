// The one message the user should see now (on the panel and on a floating label that follows the
// head), and the history of notes the tests read (state.messages).
import type { StatusLine } from '../panel.ts';
import type { CanvasLabel } from '../label.ts';
import type { LiveState } from './types.ts';

const HISTORY = 50;
const LABEL_COLOR: Record<StatusLine['tone'], string> = { error: '#ff8a8a', warn: '#ffd27a', info: '#e8e8e8', ok: '#e8e8e8' };

export class Messages {
  tone: StatusLine['tone'] = 'info';

  constructor(private readonly state: LiveState, private readonly label: CanvasLabel, private readonly changed: () => void) {}

  /** Shows `text` ('' clears it); 'ok' messages go to the panel only, not to the floating label. */
  set(text: string, tone: StatusLine['tone']): void {
    if (text === this.state.message && tone === this.tone) return;
    this.state.message = text;
    this.tone = tone;
    if (text) this.note(text);
    this.label.set(text && tone !== 'ok' ? text : '', LABEL_COLOR[tone]);
    this.changed();
  }

  /** Adds a line to the history only. */
  note(text: string): void {
    this.state.messages.push(text);
    if (this.state.messages.length > HISTORY) this.state.messages.shift();
  }

  /** The current message as a status line (none when empty). */
  line(): StatusLine | null { return this.state.message ? { text: this.state.message, tone: this.tone } : null; }
}
