// `npm run study:score -- FILE.json`: one questionnaire's answers {"1A": n, …, "5B": n} → the paper's
// embodiment scores as JSON. A missing item or a value out of range is a clear error with exit code 2.
import { pathToFileURL } from 'node:url';
import { readFileSync } from 'node:fs';
import { QuestionnaireError, scoreEmbodiment } from './questionnaire.ts';

export function main(argv: string[]): number {
  if (argv.length !== 1 || argv[0] === '--help') {
    console.error('usage: npm run study:score -- FILE.json   (FILE: {"1A": n, …, "5B": n}, integers −3…+3; "-" reads standard input)');
    return 2;
  }
  let text: string;
  try { text = readFileSync(argv[0] === '-' ? 0 : argv[0], 'utf8'); } catch (e) { console.error(`study:score: cannot read ${argv[0]}: ${(e as Error).message}`); return 2; }
  let raw: unknown;
  try { raw = JSON.parse(text); } catch (e) { console.error(`study:score: ${argv[0]} is not JSON: ${(e as Error).message}`); return 2; }
  try {
    console.log(JSON.stringify(scoreEmbodiment(raw)));
    return 0;
  } catch (e) {
    if (e instanceof QuestionnaireError) { console.error(`study:score: ${e.message}`); return 2; }
    throw e;
  }
}
// Run only as a program, so that tests can import main().
if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) process.exitCode = main(process.argv.slice(2));
