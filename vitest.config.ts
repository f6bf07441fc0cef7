import { defineConfig } from 'vitest/config';

// Unit and integration suites run in Node; the browser end-to-end suite (tests/e2e) has its own config.
export default defineConfig({
  test: {
    include: ['tests/**/*.test.ts'],
    exclude: ['tests/e2e/**', 'node_modules/**'],
    environment: 'node',
    testTimeout: 60000,
  },
});
