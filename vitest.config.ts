import { defineConfig } from 'vitest/config';

// Unit and integration suites run in Node; the browser end-to-end suite (tests/e2e) has its own config.
export default defineConfig({
  test: {
    include: ['tests/**/*.test.ts'],
    exclude: ['tests/e2e/**', 'node_modules/**'],
    environment: 'node',
    testTimeout: 60000,
    // gl-matrix through Vite's transform like the engine's own modules: loaded as an external CommonJS
    // module its calls kept the IK's solve() from being optimised in the test runner (boxed doubles: 40 B
    // per frame in the allocation test, 0 in the Node build and in the browser).
    server: { deps: { inline: ['gl-matrix'] } },
  },
});
