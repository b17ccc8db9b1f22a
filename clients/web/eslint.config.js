// ESLint for the page's TypeScript, as ruff is for the Python: typescript-eslint's strict rules, and
// no empty catch (a comment in it must say why nothing is done).
import js from "@eslint/js";
import tseslint from "typescript-eslint";

export default tseslint.config(
  { ignores: ["dist/**", "dist-test/**", "node_modules/**", "src/contract.ts"] },
  js.configs.recommended,
  ...tseslint.configs.strict,
  {
    languageOptions: { globals: { window: "readonly", document: "readonly", console: "readonly" } },
    rules: { "no-empty": ["error", { allowEmptyCatch: false }] },
  },
  {
    // an AudioWorklet module runs in the worklet's own global scope
    files: ["public/capture-worklet.js"],
    languageOptions: {
      globals: { AudioWorkletProcessor: "readonly", sampleRate: "readonly", registerProcessor: "readonly" },
    },
  },
  {
    // Tests reach into the page through page.evaluate and window hooks, which are untyped by nature,
    // and assert on what they found: `any` and `!` are how they say "this must be there".
    files: ["e2e/**", "perf/**", "test/**"],
    rules: { "@typescript-eslint/no-explicit-any": "off", "@typescript-eslint/no-non-null-assertion": "off" },
  },
);
