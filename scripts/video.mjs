#!/usr/bin/env node
// `npm run video -- RECORDING.cmrec --out clip.webm [options]`: renders the crowd-study clip of a recording
// (src/video/clip.ts) in headless Chromium and writes the WebM. The app is built with Vite into a temp
// folder and served on loopback; the page video.html does the rendering and the encoding (WebCodecs in the
// browser — Node has none), and hands the file back. Options: docs/video.md.
import { build, preview } from 'vite';
import { chromium } from 'playwright-core';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

const ROOT = resolve(import.meta.dirname, '..');
const USAGE = `npm run video -- RECORDING.cmrec --out clip.webm [--fps 30|60] [--from S] [--to S]
      [--coolmoves left|right] [--labels A,B] [--size 960x540] [--codec vp9|vp8] [--bitrate BPS]
  RECORDING   a recording file (the desktop page's Recordings list exports them)
  --out       the WebM to write (required)
  --fps       30 or 60 (default 30)
  --from/--to seconds on the recording's time axis (default: all of it)
  --coolmoves the screen side of the blue CoolMoves skeleton (default left; IK takes the other)
  --labels    draw these two labels above the left and right skeleton (e.g. A,B; default none)
  --size      width x height in pixels (default 960x540)
  --codec     vp9 (default) or vp8`;

function parse(argv) {
  const o = { fps: 30, coolmovesSide: 'left', labels: null, width: 960, height: 540, codec: 'vp9' };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => { const x = argv[++i]; if (x === undefined) throw new Error(`${a} needs a value`); return x; };
    switch (a) {
      case '--out': o.out = v(); break;
      case '--fps': o.fps = Number(v()); if (o.fps !== 30 && o.fps !== 60) throw new Error('--fps is 30 or 60'); break;
      case '--from': o.from = Number(v()); break;
      case '--to': o.to = Number(v()); break;
      case '--coolmoves': o.coolmovesSide = v(); if (!['left', 'right'].includes(o.coolmovesSide)) throw new Error('--coolmoves is left or right'); break;
      case '--labels': { const l = v().split(','); if (l.length !== 2) throw new Error('--labels takes two labels, e.g. A,B'); o.labels = { left: l[0], right: l[1] }; break; }
      case '--size': { const m = /^(\d+)x(\d+)$/.exec(v()); if (!m) throw new Error('--size is WxH, e.g. 960x540'); o.width = +m[1]; o.height = +m[2]; if (o.width % 2 || o.height % 2) throw new Error('--size needs even numbers'); break; }
      case '--codec': o.codec = v(); if (!['vp9', 'vp8'].includes(o.codec)) throw new Error('--codec is vp9 or vp8'); break;
      case '--bitrate': o.bitrate = Number(v()); break;
      case '--help': case '-h': o.help = true; break;
      default:
        if (a.startsWith('--') || o.recording) throw new Error(`unknown argument ${a}\n${USAGE}`);
        o.recording = a;
    }
  }
  return o;
}

async function main() {
  const o = parse(process.argv.slice(2));
  if (o.help) { console.log(USAGE); return 0; }
  if (!o.recording || !o.out) throw new Error(`a recording and --out are required\n${USAGE}`);
  const recording = readFileSync(o.recording);
  const outDir = mkdtempSync(join(tmpdir(), 'coolmoves-video-'));
  const t0 = Date.now();
  let server, browser;
  try {
    await build({ root: ROOT, configFile: join(ROOT, 'vite.config.ts'), logLevel: 'warn', build: { outDir, emptyOutDir: true } });
    server = await preview({ root: ROOT, configFile: join(ROOT, 'vite.config.ts'), logLevel: 'warn', build: { outDir }, preview: { host: '127.0.0.1', port: 0, open: false } });
    const url = server.resolvedUrls?.local?.[0] ?? `http://127.0.0.1:${server.httpServer.address().port}/`;
    browser = await chromium.launch({
      executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', headless: true,
      args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-first-run', '--disable-extensions'],
    });
    const page = await browser.newPage({ viewport: { width: 320, height: 200 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(new URL('video.html', url).href);
    await page.waitForFunction(() => !!window.__coolmovesVideo, null, { timeout: 30_000 });
    const { from, to, fps, coolmovesSide, labels, width, height, codec, bitrate } = o;
    const result = await page.evaluate(async ({ b64, opts }) => window.__coolmovesVideo.renderBase64(b64, opts),
      { b64: recording.toString('base64'), opts: { from, to, fps, coolmovesSide, labels, width, height, codec, bitrate } });
    if (errors.length) console.warn(`video: the page reported:\n  ${errors.join('\n  ')}`);
    const bytes = Buffer.from(result.webm, 'base64');
    writeFileSync(o.out, bytes);
    console.log(`video: ${o.out}: ${result.frames} frames at ${fps} fps (${(result.frames / fps).toFixed(2)} s of recording ${result.from.toFixed(2)}–${result.to.toFixed(2)} s), ${width}×${height} ${codec}, ${(bytes.length / 1e6).toFixed(2)} MB, ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    return 0;
  } finally {
    await browser?.close();
    await server?.close();
    rmSync(outDir, { recursive: true, force: true });
  }
}

main().then((code) => { process.exitCode = code; }, (e) => { console.error(`video: ${e.message}`); process.exitCode = 2; });
