import { defineConfig } from "vite";

export default defineConfig({
  base: "./",
  build: { outDir: "dist", emptyOutDir: true, chunkSizeWarningLimit: 900, target: "es2022" },
  server: { proxy: { "/v1": "http://127.0.0.1:8000" } },
});
