import { defineConfig } from 'vite';

// kd-tree-javascript and mnemonist are only imported from the Worker; Vite's dependency scanner does not
// follow `new URL(..., import.meta.url)` workers, so without this the dev server re-optimises on first load
// and reloads the page mid-session. iwer likewise: the app imports it dynamically, only for ?emulate=1.
export default defineConfig({
  server: { host: '127.0.0.1', port: 5173 },
  preview: { host: '127.0.0.1', port: 4173 },
  optimizeDeps: { include: ['kd-tree-javascript', 'mnemonist', 'iwer'] },
  worker: { format: 'es' },
  build: { target: 'es2022', chunkSizeWarningLimit: 1500 },
});
