// The recordings list (desktop page): name, date, duration, activity of every recording in this browser,
// with rename, delete, export to a .cmrec file, import of one, and play (the replay mode, ?replay=ID).
import { recordingStore } from './control.ts';
import type { StoredRecording } from '../../recording/store.ts';

/** Offers bytes as a file download. */
export function downloadBytes(bytes: Uint8Array, name: string, type = 'application/octet-stream'): void {
  const url = URL.createObjectURL(new Blob([bytes as BlobPart], { type }));
  const a = document.createElement('a');
  a.href = url; a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

export const fileName = (r: Pick<StoredRecording, 'name'>): string => `${r.name.replace(/[^\w.-]+/g, '_') || 'recording'}.cmrec`;

function fmtDuration(s: number): string {
  const m = Math.floor(s / 60);
  return m ? `${m} min ${Math.round(s - 60 * m)} s` : `${s.toFixed(1)} s`;
}

export class RecordingsList {
  readonly el = document.createElement('div');
  private readonly body = document.createElement('tbody');
  private readonly note = document.createElement('p');

  constructor(parent: HTMLElement = document.body) {
    const el = this.el;
    el.id = 'recordings';
    el.hidden = true;
    el.style.cssText = 'position:fixed;right:10px;top:10px;max-height:70vh;overflow:auto;background:rgba(16,20,28,.92);padding:8px 10px;border-radius:8px;font:12px system-ui;color:#e6e6e6;z-index:6;min-width:420px';
    const head = document.createElement('div');
    head.style.cssText = 'display:flex;gap:8px;align-items:center;margin-bottom:6px';
    const title = document.createElement('b'); title.textContent = 'Recordings';
    const importBtn = document.createElement('label');
    importBtn.textContent = 'Import…';
    importBtn.style.cssText = 'cursor:pointer;text-decoration:underline';
    const input = document.createElement('input');
    input.type = 'file'; input.accept = '.cmrec,application/octet-stream'; input.hidden = true; input.id = 'recordings-import';
    input.addEventListener('change', () => { const f = input.files?.[0]; if (f) void this.importFile(f); input.value = ''; });
    importBtn.appendChild(input);
    const close = document.createElement('button'); close.textContent = '×'; close.addEventListener('click', () => { el.hidden = true; });
    head.append(title, importBtn, close);
    const table = document.createElement('table');
    table.style.cssText = 'border-collapse:collapse;width:100%';
    table.innerHTML = '<thead><tr><th align=left>name</th><th align=left>date</th><th>duration</th><th>activity</th><th></th></tr></thead>';
    table.appendChild(this.body);
    el.append(head, table, this.note);
    parent.appendChild(el);
  }

  async toggle(): Promise<void> { this.el.hidden = !this.el.hidden; if (!this.el.hidden) await this.refresh(); }

  async refresh(): Promise<void> {
    const store = await recordingStore();
    const rows = await store.list();
    this.body.replaceChildren(...rows.map((r) => this.row(r)));
    this.note.textContent = rows.length ? '' : 'No recordings yet: press Record on the panel (in the headset or here).';
  }

  private row(r: StoredRecording): HTMLTableRowElement {
    const tr = document.createElement('tr');
    tr.dataset.id = r.id;
    const name = document.createElement('td');
    name.textContent = r.name; name.title = 'double-click to rename'; name.className = 'rec-name';
    name.addEventListener('dblclick', () => void this.rename(r));
    const cell = (text: string) => { const td = document.createElement('td'); td.textContent = text; td.style.padding = '2px 6px'; return td; };
    const actions = document.createElement('td');
    const btn = (label: string, cls: string, fn: () => void) => { const b = document.createElement('button'); b.textContent = label; b.className = cls; b.addEventListener('click', fn); actions.appendChild(b); };
    btn('Play', 'rec-play', () => { location.search = `?replay=${encodeURIComponent(r.id)}`; });
    btn('Rename', 'rec-rename', () => void this.rename(r));
    btn('Export', 'rec-export', () => void this.exportOne(r));
    btn('Delete', 'rec-delete', () => void this.remove(r));
    tr.append(name, cell(new Date(r.created).toLocaleString()), cell(fmtDuration(r.duration) + (r.finished ? '' : ' (cut off)')), cell(r.activity), actions);
    return tr;
  }

  private async rename(r: StoredRecording): Promise<void> {
    const name = prompt('Rename the recording', r.name);
    if (name === null) return;
    await this.guard(async (s) => s.rename(r.id, name));
  }

  private async remove(r: StoredRecording): Promise<void> {
    if (!confirm(`Delete "${r.name}"?`)) return;
    await this.guard(async (s) => s.remove(r.id));
  }

  private async exportOne(r: StoredRecording): Promise<void> {
    await this.guard(async (s) => downloadBytes(await s.exportFile(r.id), fileName(r)));
  }

  private async importFile(f: File): Promise<void> {
    await this.guard(async (s) => { const row = await s.importFile(new Uint8Array(await f.arrayBuffer()), f.name.replace(/\.cmrec$/, '')); this.note.textContent = `Imported "${row.name}".`; });
  }

  private async guard(fn: (s: Awaited<ReturnType<typeof recordingStore>>) => Promise<void>): Promise<void> {
    try { await fn(await recordingStore()); await this.refresh(); } catch (e) { this.note.textContent = (e as Error).message; }
  }
}
