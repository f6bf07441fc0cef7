import { defineConfig } from 'vite';
import { resolve } from 'node:path';
import { relayPlugin } from './src/relay/vite-plugin.ts';
import { binaryTypesPlugin } from './src/serve/binary-types.ts';

// kd-tree-javascript and mnemonist are only imported from the Worker; Vite's dependency scanner does not
// follow `new URL(..., import.meta.url)` workers, so without this the dev server re-optimises on first load
// and reloads the page mid-session. iwer likewise: the app imports it dynamically, only for ?emulate=1.
//
// Every way the app is served (`npm start`, `npm run serve:quest` in both modes, `vite preview`, and the e2e
// suite, which all read this file) sends the cross-origin isolation headers: `crossOriginIsolated` is then true,
// so the page and the engine Worker may share memory (SharedArrayBuffer, src/worker/shared-frames.ts) and
// performance.now() is not coarsened to 100 µs.
//
// Why COEP `credentialless` rather than `require-corp`: under require-corp every cross-origin subresource
// must opt in with a Cross-Origin-Resource-Policy header, so a user's `?vrm=https://…` model or a texture on
// a CDN that sends CORS headers but no CORP would be blocked. credentialless loads no-cors subresources
// without cookies instead of blocking them, and CORS requests (fetch(), three's loaders) work as they do
// without isolation. What still fails is what fails anyway: fetch() cannot read another origin that sends no
// Access-Control-Allow-Origin (src/app/bodies/vrm-load.ts says so to the user, code 'cross-origin').
// Browsers without credentialless (Safari) ignore the header: the page is not isolated and the engine falls
// back to postMessage.
export const ISOLATION_HEADERS = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'credentialless',
};

export default defineConfig({
  // The spectator relay (src/relay/), mounted on whichever server serves the page: ws(s)://<page origin>/relay.
  // Binary content types for the databases, recordings and avatars, so no server gzips them on the fly
  // (src/serve/binary-types.ts).
  plugins: [relayPlugin(), binaryTypesPlugin()],
  server: { host: '127.0.0.1', port: 5173, headers: ISOLATION_HEADERS },
  preview: { host: '127.0.0.1', port: 4173, headers: ISOLATION_HEADERS },
  optimizeDeps: { include: ['kd-tree-javascript', 'mnemonist', 'iwer', 'idb', 'mediabunny'] },
  worker: { format: 'es' },
  // Pages: the app (index.html), the researcher's study desk (study.html), the crowd study (crowd.html) and
  // the side-by-side clip from a recording (video.html; npm run video drives it).
  build: {
    target: 'es2022', chunkSizeWarningLimit: 1500,
    rollupOptions: { input: { main: resolve(import.meta.dirname, 'index.html'), study: resolve(import.meta.dirname, 'study.html'), crowd: resolve(import.meta.dirname, 'crowd.html'), video: resolve(import.meta.dirname, 'video.html') } },
  },
});
