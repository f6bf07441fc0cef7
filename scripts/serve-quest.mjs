#!/usr/bin/env node
// `npm run serve:quest`: serves the app over HTTPS on the local network, so a Quest (or any headset's
// browser) on the same Wi-Fi can open it — WebXR needs a secure origin, and a LAN address is only
// secure over HTTPS. A self-signed certificate is made once by @vitejs/plugin-basic-ssl (kept in
// .cert/, git-ignored); the headset's browser asks to accept it the first time.
//
//   node scripts/serve-quest.mjs              Vite dev server (hot reload) on 0.0.0.0:5174
//   node scripts/serve-quest.mjs --build      build first, then serve the build (vite preview): faster in the headset
//   node scripts/serve-quest.mjs --port 8443  another port (0: any free one)
//   node scripts/serve-quest.mjs --build --out DIR   build into DIR instead of dist/
//
// Both modes read vite.config.ts, so both send the cross-origin isolation headers (COOP + COEP) the
// engine's shared-memory frame exchange needs (tests/e2e/isolation.e2e.ts checks each).
//
// It prints the URL for every non-internal IPv4 address with a QR code (the Quest's browser can't
// scan one, but a phone can, and the code doubles as an easy-to-read copy of the address).
// The spectator relay (src/relay/) rides on the same HTTPS server (vite.config.ts's plugin): wss:// on the page's origin.
import { build, createServer, preview } from 'vite';
import basicSsl from '@vitejs/plugin-basic-ssl';
import QRCode from 'qrcode';
import { networkInterfaces } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const arg = (name, fallback) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : fallback; };
const port = Number(arg('--port', process.env.PORT ?? 5174));
const useBuild = args.includes('--build');

function lanAddresses() {
  const out = [];
  for (const list of Object.values(networkInterfaces())) {
    for (const a of list ?? []) if ((a.family === 'IPv4' || a.family === 4) && !a.internal) out.push(a.address);
  }
  return out;
}

const ips = lanAddresses();
const ssl = basicSsl({ name: 'coolmoves-xr', certDir: join(root, '.cert'), domains: ['localhost', ...ips] });
const common = { root, configFile: join(root, 'vite.config.ts'), plugins: [ssl] };

let server;
if (useBuild) {
  const outDir = resolve(arg('--out', join(root, 'dist')));
  await build({ ...common, build: { outDir, emptyOutDir: true } });
  server = await preview({ ...common, build: { outDir }, preview: { host: '0.0.0.0', port, strictPort: false } });
} else {
  server = await createServer({ ...common, server: { host: '0.0.0.0', port, strictPort: false } });
  await server.listen();
}

const address = server.httpServer?.address();
const actualPort = typeof address === 'object' && address ? address.port : port;
console.log(`\nCoolMoves XR over HTTPS (${useBuild ? 'built, vite preview' : 'vite dev server'}), port ${actualPort}`);
console.log('On the headset: same Wi-Fi, open the address below in the browser, accept the self-signed');
console.log('certificate once (Advanced → Proceed), then press "Enter VR".\n');
if (ips.length === 0) console.log('  (no LAN IPv4 address found: is this machine on a network?)');
for (const ip of ips) {
  const url = `https://${ip}:${actualPort}/`;
  console.log(`  ${url}`);
  console.log(await QRCode.toString(url, { type: 'terminal', small: true }));
}
console.log(`  local: https://localhost:${actualPort}/   spectators: the headset's panel shows a room code → open /?spectator=CODE on any device (or /?spectator=1 for the list)   emulated headset: ?emulate=1\n`);

const stop = async () => { await server.close(); process.exit(0); };
process.on('SIGINT', stop);
process.on('SIGTERM', stop);
