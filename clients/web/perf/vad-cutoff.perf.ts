// Run by bench/vad_cutoff.py: how long the VAD finds each recording's voice to be, and what a
// shortest-command cut-off (minS) would keep and drop — on the shared recordings, on generated
// short keywords, and on clicks and taps that must still be dropped. Prints a table.

import { test } from "vitest";
import { readdirSync, readFileSync } from "node:fs";
import { basename, join } from "node:path";
import { DEFAULTS, Vad } from "../src/vad";
import { decodeWav } from "../src/wav";

const CUTS = [0.08, 0.1, 0.12, 0.15, 0.2, 0.25];

/** The voiced length of the first thing the VAD hears in each WAV (null: it heard nothing). */
function voicedLengths(dir: string): number[] {
  const out: number[] = [];
  for (const name of readdirSync(dir)
    .filter((n) => n.endsWith(".wav"))
    .sort()) {
    const x = decodeWav(readFileSync(join(dir, name)).buffer as ArrayBuffer).samples;
    const vad = new Vad({ minS: 0 });
    const tail = new Float32Array(16000 * Math.ceil(DEFAULTS.silenceS + 0.2));
    const ev = [...vad.feed(x), ...vad.feed(tail)].find((e) => e.type !== "start");
    if (ev && "voicedS" in ev) out.push(ev.voicedS);
  }
  return out;
}

const q = (xs: number[], p: number) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil(p * s.length) - 1))];
};

test("VAD cut-off", () => {
  const sets = (process.env.MRPOS_VAD_SETS ?? "").split(";").filter(Boolean); // name=dir=what must happen;...
  const head = `| set | what must happen | n | shortest | p5 | median | ${CUTS.map((c) => `kept at ${c} s`).join(" | ")} | kept by the old rule |`;
  const lines = [head, `|${"---|".repeat(7 + CUTS.length)}`];
  const onset = DEFAULTS.onsetFrames * DEFAULTS.frameS; // the old rule did not count the onset frames, and cut at 0.25 s
  for (const entry of sets) {
    const [name, dir, must] = entry.split("=");
    const xs = voicedLengths(dir);
    if (!xs.length) continue;
    const kept = [
      ...CUTS.map((c) => `${xs.filter((v) => v >= c).length}/${xs.length}`),
      `${xs.filter((v) => v - onset >= 0.25).length}/${xs.length}`,
    ];
    lines.push(
      `| ${name || basename(dir)} | ${must} | ${xs.length} | ${q(xs, 0).toFixed(2)} s | ${q(xs, 0.05).toFixed(2)} s | ${q(xs, 0.5).toFixed(2)} s | ${kept.join(" | ")} |`,
    );
  }
  console.log(
    `\nVAD voiced length (onset frames counted, closing silence not), threshold ${DEFAULTS.thresholdDb} dBFS, today's cut-off ${DEFAULTS.minS} s\n${lines.join("\n")}`,
  );
});
