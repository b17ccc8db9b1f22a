// Run by bench/web_client.py: end of speech -> beacon drawn in the page, over the shared Add
// commands, in Debian's Chromium against a real server; and the page's load time. Prints a table.

import { test } from "vitest";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { SPEECH, api, command, launch, open, ready, speakPointing } from "../e2e/harness";

const WARMUP = 2;

function quantile(xs: number[], q: number): number {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.ceil(q * s.length) - 1)];
}

/** Chromium's start-up includes its GPU process's (software GL: 0.5-1 s for the first WebGL
 * context); a person's browser has it running already, so it is started before the clock. */
async function warmGpu(browser: Awaited<ReturnType<typeof launch>>): Promise<void> {
  const page = await browser.newPage();
  await page.evaluate(() => {
    const gl = document.createElement("canvas").getContext("webgl2");
    gl?.clear(gl.COLOR_BUFFER_BIT);
    gl?.finish();
  });
  await page.close();
}

// A write through the API by "another client" (this process), timed until the open page has drawn it.
async function othersChange(times: number): Promise<number[]> {
  const browser = await launch();
  const out: number[] = [];
  try {
    const page = await open(browser);
    await ready(page);
    const [label] = await api<any[]>("GET", "/v1/labels");
    for (let i = 0; i < times + WARMUP; i++) {
      const t0 = Date.now();
      const b = await api<any>("POST", "/v1/beacons", {
        position: { x: -2 + 0.1 * i, y: 0, z: -2 },
        label_id: label.id,
      });
      await page.waitForFunction((id) => (window as any).mrpos.drawn().beacons.some((x: any) => x.id === id), b.id, {
        polling: 5,
      });
      if (i >= WARMUP) out.push(Date.now() - t0);
      await api("DELETE", `/v1/beacons/${b.id}`);
    }
  } finally {
    await browser.close();
  }
  return out;
}

/** The page's own clock from its navigation's start (Navigation Timing's time origin) to its
 * "mrpos:ready" mark: the standard measure of a page load, the tab's creation not in it. */
async function fromNavigation(page: Page): Promise<number> {
  return page.evaluate(() => performance.getEntriesByName("mrpos:ready")[0].startTime);
}

test("end of speech -> beacon drawn", async () => {
  const manifest = readFileSync(join(SPEECH, "manifest.tsv"), "utf8")
    .trim()
    .split("\n")
    .slice(1)
    .map((l) => l.split("\t"));
  const known = new Set((await api<any[]>("GET", "/v1/labels")).map((l) => l.name));
  const adds = manifest.filter(
    ([, , mode, , labels]) => mode === "add" && labels && labels.split("|").every((x) => known.has(x)),
  );
  const rows: Record<string, number[]> = {};
  const loads: number[] = [],
    again: number[] = [],
    tabs: number[] = [],
    againTabs: number[] = [];
  let k = 0;
  for (const [id, , , , labels] of adds) {
    const c = command(id);
    const browser = await launch(c.wav);
    try {
      await warmGpu(browser);
      const t0 = Date.now();
      const page = await open(browser);
      await ready(page);
      tabs.push(Date.now() - t0);
      loads.push(await fromNavigation(page));
      await page.getByRole("button", { name: "Beacon" }).click();
      await page.getByRole("button", { name: "Add" }).click();
      const answer = await speakPointing(page, c);
      await page.waitForFunction(() => (window as any).mrpos.timings.length > 0); // after the frame that shows it
      const t = await page.evaluate(() => {
        const m = (window as any).mrpos;
        return m.timings[m.timings.length - 1];
      });
      const n = labels.split("|").length;
      if (k++ >= WARMUP && answer.outcome === "created")
        (rows[`${n} place${n > 1 ? "s" : ""}`] ??= []).push(t.drawn - t.endOfSpeech);
      // the page opened again in the same browser: its script and shaders in Chromium's caches, as on a return visit
      await page.close();
      const t1 = Date.now();
      const second = await open(browser);
      await ready(second);
      againTabs.push(Date.now() - t1);
      again.push(await fromNavigation(second));
    } finally {
      await browser.close();
    }
    for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
  }
  const lines = ["| measure | n | median | p95 | max |", "|---|---|---|---|---|"];
  for (const [name, xs] of Object.entries(rows).sort()) {
    lines.push(
      `| end of speech -> beacon drawn, ${name} | ${xs.length} | ${Math.round(quantile(xs, 0.5))} ms | ${Math.round(quantile(xs, 0.95))} ms | ${Math.round(Math.max(...xs))} ms |`,
    );
  }
  const live = await othersChange(20);
  lines.push(
    `| another client's write sent -> drawn (write round trip included) | ${live.length} | ${Math.round(quantile(live, 0.5))} ms | ${Math.round(quantile(live, 0.95))} ms | ${Math.round(Math.max(...live))} ms |`,
  );
  for (const [name, xs] of [
    ["page load (navigation start) -> signed in and drawn, first visit (a new browser profile)", loads],
    ["page load (navigation start) -> signed in and drawn, again in the same browser", again],
    ["the same with the tab's opening (new tab, its renderer process) before it, first visit", tabs],
    ["the same with the tab's opening before it, again in the same browser", againTabs],
  ] as const) {
    lines.push(
      `| ${name} | ${xs.length} | ${Math.round(quantile(xs, 0.5))} ms | ${Math.round(quantile(xs, 0.95))} ms | ${Math.round(Math.max(...xs))} ms |`,
    );
  }
  console.log(
    `\nweb client (${adds.length} shared Add commands, first ${WARMUP} excluded as warm-up; Chromium and its GPU process already started)\n` +
      lines.join("\n"),
  );
});
