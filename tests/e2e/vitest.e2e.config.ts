import { defineConfig } from 'vitest/config';

// The browser end-to-end suite: the real app, built once by Vite into a temp directory, served by
// `vite preview` on a free port (global-setup.ts) and driven in headless Debian Chromium through
// playwright-core, with IWER emulating the headset. Files run one after another (two cores, software
// WebGL: parallel browsers would only slow each other down).
export default defineConfig({
  test: {
    include: ['tests/e2e/**/*.e2e.ts'],
    environment: 'node',
    globalSetup: ['tests/e2e/global-setup.ts'],
    fileParallelism: false,
    testTimeout: 90_000,
    hookTimeout: 90_000,
    reporters: ['default'],
  },
});
