// What the end-to-end specs share: Debian's Chromium with a WAV as its microphone, the page
// signed in, the API beside it, and the shared recordings with their pointer traces.

import { readFileSync, writeFileSync, mkdirSync } from "node:fs";
import { createRequire } from "node:module";
import { join } from "node:path";
import { chromium, type Browser, type Page } from "playwright-core";
import { decodeWav, encodeWav } from "../src/wav";

export const URL_ = process.env.MRPOS_URL ?? "http://127.0.0.1:8000";
export const TOKEN = process.env.MRPOS_TOKEN ?? "";
export const SPEECH = process.env.MRPOS_SPEECH ?? "../../../shared/speech";
export const OUT = process.env.MRPOS_OUT ?? "e2e-output";
mkdirSync(OUT, { recursive: true });

export interface Sample {
  t: number;
  x: number;
  y: number;
  z: number;
}
export interface Truth {
  x: number;
  y: number;
  z: number;
  label: string;
  yaw_deg: number | null;
}
export interface Command {
  id: string;
  wav: string;
  pointer: Sample[];
  truth: Truth[];
}

/** A spoken Add of recording ``id`` sent straight to POST /v1/interactions on the page's token,
 * as the page would send it: what a manual trial must refuse. */
export async function spokenAdd(id = "u01_enus"): Promise<Response> {
  const form = new FormData();
  form.append("audio", new Blob([readFileSync(join(SPEECH, `${id}.wav`))], { type: "audio/wav" }), "say.wav");
  form.append("request", JSON.stringify({ mode: "add", pointer: [] }));
  return fetch(`${URL_}/v1/interactions`, {
    method: "POST",
    headers: { Authorization: `Bearer ${TOKEN}` },
    body: form,
  });
}

export function command(id: string): Command {
  const trace = JSON.parse(readFileSync(join(SPEECH, "pointer", `${id}.json`), "utf8"));
  return { id, wav: join(SPEECH, `${id}.wav`), pointer: trace.pointer, truth: trace.truth };
}

/** Several commands in one WAV, each after ``gapS`` of silence: one page can speak them all. */
export function joined(ids: string[], gapS = 2.5): { wav: string; commands: Command[] } {
  const parts: Float32Array[] = [];
  for (const id of ids) {
    parts.push(new Float32Array(Math.round(16000 * gapS)));
    parts.push(decodeWav(readFileSync(join(SPEECH, `${id}.wav`)).buffer as ArrayBuffer).samples);
  }
  parts.push(new Float32Array(16000 * 2));
  const all = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
  let k = 0;
  for (const p of parts) {
    all.set(p, k);
    k += p.length;
  }
  const wav = join(OUT, `${ids.join("+")}.wav`);
  writeFileSync(wav, Buffer.from(encodeWav(all)));
  return { wav, commands: ids.map(command) };
}

export async function api<T = any>(method: string, path: string, body?: unknown, token = TOKEN): Promise<T> {
  const r = await fetch(URL_ + path, {
    method,
    headers: { Authorization: `Bearer ${token}`, ...(body ? { "Content-Type": "application/json" } : {}) },
    body: body ? JSON.stringify(body) : undefined,
  });
  if (!r.ok) throw new Error(`${method} ${path}: ${r.status} ${await r.text()}`);
  return (await r.json()) as T;
}

/**
 * Debian's Chromium, headless, as on a machine without a GPU: WebGL on SwiftShader (software GL),
 * the page composited in software. (Forcing ANGLE onto SwiftShader for everything,
 * ``--use-angle=swiftshader``, also puts Chromium's own compositor on the emulated GPU, which no
 * browser does by itself: its frames then queue before the page's WebGL work in the GPU process
 * and page load measured 1.3-2.1 s instead of 1.0-1.5 s on 2 cores.)
 */
export async function launch(wav?: string): Promise<Browser> {
  const args = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--enable-unsafe-swiftshader",
    "--autoplay-policy=no-user-gesture-required",
    "--use-fake-ui-for-media-stream",
    "--use-fake-device-for-media-stream",
  ];
  if (wav) args.push(`--use-file-for-fake-audio-capture=${wav}%noloop`);
  return chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", headless: true, args });
}

/** What the page wrote to its console as warnings and errors (three.js warns there). */
export const warnings = new WeakMap<Page, string[]>();
/** Every Content-Security-Policy violation any page reported; ``closeAll`` fails on one. */
export const policyViolations: string[] = [];

export async function open(
  browser: Browser,
  query = "",
  token = TOKEN,
  viewport = { width: 1280, height: 800 },
  touch = false,
): Promise<Page> {
  const page = await browser.newPage({ viewport, hasTouch: touch, isMobile: touch });
  const said: string[] = [];
  warnings.set(page, said);
  page.on("pageerror", (e) => {
    console.error("page error:", e.message);
    said.push(e.message);
  });
  page.on("console", (m) => {
    if (m.type() === "warning" || m.type() === "error") said.push(m.text());
    if (/Content Security Policy/i.test(m.text())) policyViolations.push(`${page.url().split("#")[0]}: ${m.text()}`);
  });
  await page.goto(`${URL_}/${query}#token=${token}`);
  return page;
}

export async function ready(page: Page): Promise<void> {
  await page.waitForFunction(() => (window as any).mrpos?.ready === true, null, { timeout: 20_000 });
}

export const hooks = (page: Page) =>
  page.evaluate(() => {
    const m = (window as any).mrpos;
    return { speaking: m.speaking, busy: m.busy, mode: m.mode, answers: m.answers.length, seq: m.seq };
  });

/**
 * Wait until the VAD hears the command, then keep the mouse on the trace sample for the page's
 * own time since voice onset, until the command ends: the page's clock leads, so a busy machine
 * delays both alike.
 */
export async function speakPointing(page: Page, c: Command, timeoutS = 20): Promise<any> {
  const before = (await hooks(page)).answers;
  await page.waitForFunction(() => (window as any).mrpos.speaking === true, null, {
    timeout: timeoutS * 1000,
    polling: 10,
  });
  const screen = await page.evaluate(
    (pts) => pts.map((p) => (window as any).mrpos.project(p)),
    c.pointer.map((s) => ({ x: s.x, y: 0, z: s.z })),
  );
  for (;;) {
    const now = await page.evaluate(() => {
      const m = (window as any).mrpos;
      return m.speaking ? (performance.now() - m.onset) / 1000 : -1;
    });
    if (now < 0) break;
    let k = 0;
    while (k + 1 < c.pointer.length && c.pointer[k + 1].t <= now) k++;
    await page.mouse.move(screen[k].x, screen[k].y);
    await page.waitForTimeout(15);
  }
  await page.waitForFunction((n) => (window as any).mrpos.answers.length > n, before, { timeout: 60_000 });
  return page.evaluate(() => {
    const m = (window as any).mrpos;
    return m.answers[m.answers.length - 1];
  });
}

export function yawDeg(q: { x: number; y: number; z: number; w: number }): number {
  return (Math.atan2(2 * (q.w * q.y + q.x * q.z), 1 - 2 * (q.x * q.x + q.y * q.y)) * 180) / Math.PI;
}

export function atTruth(b: { position: Sample; rotation: any }, t: Truth): { d: number; yaw: number } {
  const d = Math.hypot(b.position.x - t.x, b.position.z - t.z);
  const yaw = Math.abs(((yawDeg(b.rotation) - (t.yaw_deg ?? 0) + 540) % 360) - 180);
  return { d, yaw };
}

/** Every beacon deleted: a test's "beacon nearest the pointer" is then its own. */
export async function clearBeacons(): Promise<void> {
  for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
}

export async function beaconAt(x: number, z: number, labelName = "chair"): Promise<any> {
  const labels = await api<any[]>("GET", "/v1/labels");
  const label = labels.find((l) => l.name === labelName);
  return api<any>("POST", "/v1/beacons", { position: { x, y: 0, z }, label_id: label.id });
}

/** A browser (its microphone playing ``wav``) with the page open and signed in; closed by ``closeAll``. */
const opened: Browser[] = [];
export async function pageWith(
  wav?: string,
  viewport?: { width: number; height: number },
  touch = false,
): Promise<Page> {
  const b = await launch(wav);
  opened.push(b);
  const page = await open(b, "", TOKEN, viewport, touch);
  await ready(page);
  return page;
}
export async function closeAll(): Promise<void> {
  for (const b of opened.splice(0)) await b.close();
  const seen = policyViolations.splice(0);
  if (seen.length) throw new Error(`the page broke its Content-Security-Policy:\n${seen.join("\n")}`);
}

/** A command made of a WAV and a pointer resting at one floor spot for all of it. */
export function restingAt(wav: string, x: number, z: number, truth: Truth[] = []): Command {
  return {
    id: wav,
    wav,
    pointer: [
      { t: 0, x, y: 0, z },
      { t: 30, x, y: 0, z },
    ],
    truth,
  };
}

export const drawnIds = (page: Page) =>
  page.evaluate(() => (window as any).mrpos.drawn().beacons.map((b: any) => b.id) as string[]);

/** axe-core's violations on ``page``, each as "impact id: targets". Evaluated through the DevTools
 * protocol: a <script> tag with axe inline would be refused by the page's policy (script-src
 * 'self'), which is the point of it. */
export async function axeViolations(page: Page): Promise<string[]> {
  const axe = readFileSync(createRequire(import.meta.url).resolve("axe-core/axe.min.js"), "utf8");
  await page.evaluate(axe);
  const result = await page.evaluate(() => (window as any).axe.run(document, { resultTypes: ["violations"] }));
  return result.violations.map(
    (v: any) => `${v.impact} ${v.id}: ${v.nodes.map((n: any) => n.target.join(" ")).join(", ")}`,
  );
}
