// `npm run study:analyze -- FILES… [--out DIR]`: participants' data files (exported from the headset, the
// experimenter's console or the crowd page) → the long CSV for lme4::glmer, the statistics as JSON and the
// paper's Figures 5, 7 and 8 as SVG.
import { pathToFileURL } from 'node:url';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { answerRows, parseDataFile, StudyDataError, toCsv, type AnswerRow } from './export.ts';
import { analyse } from './analysis.ts';
import { embodimentChart, preferenceChart } from './charts.ts';

export function main(argv: string[]): number {
  let out = 'study-results';
  const files: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--out') out = argv[++i];
    else if (argv[i] === '--help') { files.length = 0; break; }
    else files.push(argv[i]);
  }
  if (!files.length) { console.error('usage: npm run study:analyze -- DATA.json… [--out DIR]'); return 2; }
  const rows: AnswerRow[] = [];
  const seen = new Set<string>();
  for (const f of files) {
    let text: string;
    try { text = readFileSync(f, 'utf8'); } catch (e) { console.error(`study:analyze: cannot read ${f}: ${(e as Error).message}`); return 2; }
    try {
      const d = parseDataFile(text, f);
      if (seen.has(d.participant)) { console.error(`study:analyze: ${f}: participant ${d.participant} appears in two files`); return 2; }
      seen.add(d.participant);
      rows.push(...answerRows(d));
    } catch (e) {
      if (e instanceof StudyDataError) { console.error(`study:analyze: ${e.message}`); return 2; }
      throw e;
    }
  }
  const an = analyse(rows);
  mkdirSync(out, { recursive: true });
  writeFileSync(join(out, 'answers.csv'), toCsv(rows));
  writeFileSync(join(out, 'analysis.json'), JSON.stringify(an, null, 2) + '\n');
  writeFileSync(join(out, 'fig5-crowd.svg'), preferenceChart(an.preferences.crowd, 'Crowd study (4.2): share of answers per activity and question'));
  writeFileSync(join(out, 'fig7-agency.svg'), preferenceChart(an.preferences.agency, 'Third person with agency (4.3): share of answers'));
  writeFileSync(join(out, 'fig8-embodiment.svg'), embodimentChart(an, 'Embodiment (4.4): scores per condition, paired'));
  console.log(`${an.participants.length} participants, ${rows.length} answers → ${out}/answers.csv, analysis.json, fig5-crowd.svg, fig7-agency.svg, fig8-embodiment.svg`);
  for (const [name, cells] of [['agency', an.preferences.agency], ['crowd', an.preferences.crowd]] as const) {
    for (const c of cells.filter((x) => x.activity === 'all' && x.n > 0)) console.log(`${name} ${c.question}: CoolMoves ${c.coolmoves}/${c.n} (${(c.share * 100).toFixed(0)} %), binomial p = ${c.pValue!.toPrecision(3)}`);
  }
  for (const c of an.embodiment.comparisons.filter((x) => x.n > 0))
    console.log(`embodiment ${c.score}: CoolMoves ${c.meanCoolMoves.toFixed(2)} vs IK ${c.meanIk.toFixed(2)}, Δ ${c.meanDifference.toFixed(2)} 95% CI [${c.ci95?.map((v) => v.toFixed(2)).join(', ')}], Wilcoxon p = ${c.wilcoxonP?.toPrecision(3) ?? 'n/a'} (n = ${c.n})`);
  return 0;
}
// Run only as a program, so that tests can import main().
if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) process.exitCode = main(process.argv.slice(2));
