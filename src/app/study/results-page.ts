// study.html: the researcher's desk. Edit and validate a configuration, import many participants' data
// files (or the ones this browser holds), and see the paper's Figures 5, 7 and 8 with their statistics,
// computed by the same modules as `npm run study:analyze`, so both give the same numbers.
import { defaultConfig, parseStudyConfig, StudyConfigError, type Protocol } from '../../study/config.ts';
import { answerRows, makeDataFile, parseDataFile, StudyDataError, toCsv, type StudyDataFile } from '../../study/export.ts';
import { analyse, type StudyAnalysis } from '../../study/analysis.ts';
import { embodimentChart, preferenceChart } from '../../study/charts.ts';
import { download, loadActiveConfig, saveActiveConfig } from './active-config.ts';
import { IdbStudyStore } from './idb-store.ts';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const files = new Map<string, StudyDataFile>();
let last: StudyAnalysis | null = null;

function showConfigText(text: string): void { $<HTMLTextAreaElement>('config-text').value = text; }
function status(id: string, text: string, ok: boolean): void { const e = $(id); e.className = ok ? 'ok' : 'error'; e.textContent = text; }

function validate(): ReturnType<typeof parseStudyConfig> | null {
  try {
    const c = parseStudyConfig($<HTMLTextAreaElement>('config-text').value);
    status('config-status', `valid: ${c.name} (${c.protocol})`, true);
    return c;
  } catch (e) {
    status('config-status', e instanceof StudyConfigError ? e.message : String(e), false);
    return null;
  }
}

function addFile(name: string, text: string): void {
  try {
    const d = parseDataFile(text, name);
    files.set(d.participant, d);
  } catch (e) {
    const el = $('data-status');
    el.className = 'error';
    el.textContent += `${e instanceof StudyDataError ? e.message : `${name}: ${(e as Error).message}`}\n`;
  }
}

const fmt = (p: number | null) => (p === null ? 'n/a' : p < 0.001 ? '< .001' : p.toFixed(3));

function render(): void {
  const t = $<HTMLTableElement>('participants');
  t.innerHTML = '<tr><th>participant</th><th>protocol</th><th>events</th><th>answers</th><th>config</th><th>app</th><th>export</th></tr>';
  const rows = [...files.values()].flatMap((d) => answerRows(d));
  for (const d of files.values()) {
    const tr = t.insertRow();
    for (const v of [d.participant, d.config.protocol, d.events.length, answerRows(d).length, d.configHash, d.appVersion]) tr.insertCell().textContent = String(v);
    const cell = tr.insertCell();
    const json = document.createElement('button'); json.textContent = 'JSON'; json.dataset.export = `${d.participant}.json`;
    json.onclick = () => download(`${d.participant}.json`, JSON.stringify(d, null, 1) + '\n');
    const csv = document.createElement('button'); csv.textContent = 'CSV'; csv.dataset.export = `${d.participant}.csv`;
    csv.onclick = () => download(`${d.participant}.csv`, toCsv(answerRows(d)), 'text/csv');
    cell.append(json, csv);
  }
  last = analyse(rows);
  ($<HTMLButtonElement>('download-csv')).disabled = ($<HTMLButtonElement>('download-json')).disabled = rows.length === 0;
  const s: string[] = [];
  for (const [name, cells] of [['Crowd (4.2)', last.preferences.crowd], ['Third person with agency (4.3)', last.preferences.agency]] as const) {
    const all = cells.filter((c) => c.n > 0);
    if (!all.length) continue;
    s.push(`<h3>${name}</h3><table><tr><th>activity</th><th>question</th><th>CoolMoves</th><th>n</th><th>share</th><th>binomial p</th></tr>${all.map((c) => `<tr><td>${c.activity}</td><td>${c.question}</td><td>${c.coolmoves}</td><td>${c.n}</td><td>${(c.share * 100).toFixed(0)} %</td><td>${fmt(c.pValue)}</td></tr>`).join('')}</table>`);
  }
  const em = last.embodiment.comparisons.filter((c) => c.n > 0);
  if (em.length) s.push(`<h3>Embodiment (4.4)</h3><table><tr><th>score</th><th>n</th><th>CoolMoves</th><th>IK</th><th>difference</th><th>95 % CI</th><th>Wilcoxon p</th></tr>${em.map((c) => `<tr><td>${c.score}</td><td>${c.n}</td><td>${c.meanCoolMoves.toFixed(2)}</td><td>${c.meanIk.toFixed(2)}</td><td>${c.meanDifference.toFixed(2)}</td><td>${c.ci95 ? `${c.ci95[0].toFixed(2)} … ${c.ci95[1].toFixed(2)}` : 'n/a'}</td><td>${fmt(c.wilcoxonP)}</td></tr>`).join('')}</table>`);
  $('summary').innerHTML = s.join('') || '<p>No answers yet.</p>';
  const figs: string[] = [];
  if (last.preferences.crowd.some((c) => c.n)) figs.push(preferenceChart(last.preferences.crowd, 'Figure 5 · crowd study: share of answers'));
  if (last.preferences.agency.some((c) => c.n)) figs.push(preferenceChart(last.preferences.agency, 'Figure 7 · third person with agency'));
  if (em.length) figs.push(embodimentChart(last, 'Figure 8 · embodiment scores per condition'));
  $('figures').innerHTML = figs.join('');
  (window as unknown as { __study: unknown }).__study = { analysis: last, answers: rows.length, participants: [...files.keys()] };
}

async function readFiles(list: FileList | File[]): Promise<void> {
  $('data-status').textContent = '';
  for (const f of Array.from(list)) addFile(f.name, await f.text());
  render();
}

function init(): void {
  const active = (() => { try { return loadActiveConfig(); } catch (e) { status('config-status', `the stored configuration is invalid: ${(e as Error).message}`, false); return null; } })();
  showConfigText(JSON.stringify(active ?? defaultConfig('agency'), null, 2));
  $('load-default').onclick = () => showConfigText(JSON.stringify(defaultConfig($<HTMLSelectElement>('protocol').value as Protocol), null, 2));
  $('validate').onclick = () => validate();
  $('activate').onclick = () => { const c = validate(); if (c) { saveActiveConfig(c); status('config-status', `“${c.name}” is the active study of this browser`, true); } };
  $('download-config').onclick = () => { const c = validate(); if (c) download(`study-${c.protocol}.json`, JSON.stringify(c, null, 2) + '\n'); };
  $<HTMLInputElement>('config-file').onchange = async (ev) => { const f = (ev.target as HTMLInputElement).files?.[0]; if (f) { showConfigText(await f.text()); validate(); } };
  $<HTMLInputElement>('data-files').onchange = (ev) => { const l = (ev.target as HTMLInputElement).files; if (l) void readFiles(l); };
  const drop = $('drop');
  drop.ondragover = (e) => { e.preventDefault(); drop.classList.add('over'); };
  drop.ondragleave = () => drop.classList.remove('over');
  drop.ondrop = (e) => { e.preventDefault(); drop.classList.remove('over'); if (e.dataTransfer?.files) void readFiles(e.dataTransfer.files); };
  $('load-local').onclick = async () => {
    const store = await IdbStudyStore.open();
    let n = 0;
    for (const p of await store.participants()) {
      const m = await store.participantMeta(p);
      if (!m) continue;
      files.set(p, makeDataFile(parseStudyConfig(m.config), m.participantIndex, p, m.appVersion, await store.events(p)));
      n++;
    }
    $('local-status').textContent = `${n} participant(s) from this browser`;
    render();
  };
  $('download-csv').onclick = () => download('answers.csv', toCsv([...files.values()].flatMap((d) => answerRows(d))), 'text/csv');
  $('download-json').onclick = () => last && download('analysis.json', JSON.stringify(last, null, 2) + '\n');
  render();
}
init();
