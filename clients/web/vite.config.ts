import { fileURLToPath } from "node:url";
import { defineConfig } from "vite";

export default defineConfig({
  base: "./",
  build: {
    outDir: "dist",
    emptyOutDir: true,
    chunkSizeWarningLimit: 900,
    target: "es2022",
    // the headset page, and the experimenter's page (/study/), which loads no 3D
    rollupOptions: {
      input: {
        main: fileURLToPath(new URL("index.html", import.meta.url)),
        study: fileURLToPath(new URL("study/index.html", import.meta.url)),
      },
    },
  },
  server: { proxy: { "/v1": "http://127.0.0.1:8000" } },
});
