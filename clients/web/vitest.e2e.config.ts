import { defineConfig } from "vitest/config";

// End-to-end: real Chromium (Debian's, through playwright-core) against a real mrpos server the
// pytest wrapper started; MRPOS_URL and MRPOS_TOKEN say where.
export default defineConfig({
  test: {
    include: ["e2e/**/*.e2e.ts"],
    environment: "node",
    testTimeout: 240_000,
    hookTimeout: 120_000,
    fileParallelism: false,
  },
});
