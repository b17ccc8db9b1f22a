import { defineConfig } from "vitest/config";

// bench/web_client.py runs this; it is a measurement, not a test.
export default defineConfig({ test: { include: ["perf/**/*.perf.ts"], environment: "node", testTimeout: 1_800_000 } });
