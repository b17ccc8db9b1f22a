// WebXR immersive-ar on an emulated Meta Quest 3 (IWER, in the test build): the marker is laid on
// the floor by pointing the controller at its centre and its arrow, then the controller's ray is
// moved along a shared trace while the fake microphone says the command.

import { afterAll, beforeAll, describe, expect, test } from "vitest";
import { join } from "node:path";
import type { Browser, Page } from "playwright-core";
import { readFileSync } from "node:fs";
import { OUT, TOKEN, URL_, api, atTruth, command, joined, launch, open, ready, yawDeg } from "./harness";
import { placeTarget, targetToWorld, type Vec3 } from "../src/frames";

let browser: Browser;
beforeAll(async () => {
  for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
});
afterAll(async () => { await browser?.close(); });

/** Point the right controller's ray (or the right hand's) at ``at`` on the floor, from a hand held at ``hand``. */
async function aim(page: Page, hand: Vec3, at: Vec3, input: "controllers" | "hands" = "controllers"): Promise<void> {
  await page.evaluate(({ hand, at, input }) => {
    const d = { x: at.x - hand.x, y: at.y - hand.y, z: at.z - hand.z };
    const n = Math.hypot(d.x, d.y, d.z);
    const b = { x: d.x / n, y: d.y / n, z: d.z / n };
    // the shortest rotation taking the ray's -z onto b
    const a = { x: 0, y: 0, z: -1 };
    const cross = { x: a.y * b.z - a.z * b.y, y: a.z * b.x - a.x * b.z, z: a.x * b.y - a.y * b.x };
    const w = 1 + (a.x * b.x + a.y * b.y + a.z * b.z);
    const m = Math.hypot(cross.x, cross.y, cross.z, w);
    const c = (window as any).mrposXr[input].right;
    c.position.set(hand.x, hand.y, hand.z);
    c.quaternion.set(cross.x / m, cross.y / m, cross.z / m, w / m);
  }, { hand, at, input });
}

async function pull(page: Page): Promise<void> {
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("trigger", 1));
  await page.waitForTimeout(150);
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("trigger", 0));
  await page.waitForTimeout(150);
}

/** Enters AR and lays the printed marker, which lies at (0.4, floor, -1.5) in the headset's
 * space with its arrow toward +x, by pointing the controller at its centre and its arrow. */
async function layMarker(page: Page): Promise<{ hand: Vec3; centre: Vec3; arrowTip: Vec3; floorY: number }> {
  const enter = page.getByRole("button", { name: "Enter AR" });
  await enter.waitFor();
  await enter.click();
  await page.waitForFunction(() => (window as any).mrpos.xr?.session != null, null, { timeout: 20_000 });
  // the synthetic room's floor is wherever its hit test says
  const hand = { x: 0.1, y: 1.2, z: -0.3 };
  await aim(page, hand, { x: 0.4, y: 0, z: -1.5 });
  await page.waitForTimeout(300);
  const floorY = await page.evaluate(() => (window as any).mrpos.xr.worldHit?.y ?? 0);
  const centre = { x: 0.4, y: floorY, z: -1.5 }, arrowTip = { x: 0.7, y: floorY, z: -1.5 };
  await aim(page, hand, centre);
  await page.waitForTimeout(300);
  await pull(page);
  await expect.poll(() => page.evaluate(() => (window as any).mrpos.xr.step)).toBe("arrow");
  await aim(page, hand, arrowTip);
  await page.waitForTimeout(300);
  await pull(page);
  const why = await page.evaluate(() => ({ voice: document.getElementById("voice")!.textContent, hit: (window as any).mrpos.xr.worldHit }));
  await expect.poll(() => page.evaluate(() => (window as any).mrpos.xr.step), { message: JSON.stringify(why) }).toBe("ready");
  return { hand, centre, arrowTip, floorY };
}

/** The trigger held (or released), or the hand's pinch: the ray's floor point is where it acts. */
async function trigger(page: Page, down: boolean, input: "controllers" | "hands" = "controllers"): Promise<void> {
  await page.evaluate(({ v, input }) => {
    const right = (window as any).mrposXr[input].right;
    if (input === "hands") right.updatePinchValue(v); else right.updateButtonValue("trigger", v);
  }, { v: down ? 1 : 0, input });
  await page.waitForTimeout(200);
}

async function squeeze(page: Page): Promise<void> {
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("squeeze", 1));
  await page.waitForTimeout(150);
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("squeeze", 0));
}

describe("immersive-ar (emulated Quest 3)", () => {
  test("calibrate on the marker, point the controller along the trace, and the beacon lands at the truth", async () => {
    // 10 s of silence first: time to enter AR and lay the marker before the command is heard
    const { wav, commands: [c] } = joined(["u01_enus"], 10);
    browser = await launch(wav);
    const page = await open(browser, "?emulate-xr");
    await ready(page);
    const { hand, centre, arrowTip, floorY } = await layMarker(page);

    await squeeze(page); // grip: the next mode, Add
    await expect.poll(() => page.evaluate(() => (window as any).mrpos.mode)).toBe("add");

    const placement = placeTarget(centre, arrowTip);
    await page.waitForFunction(() => (window as any).mrpos.speaking === true, null, { timeout: 30_000 });
    const start = Date.now();
    for (const s of c.pointer) {
      const wait = start + s.t * 1000 - Date.now();
      if (wait > 0) await page.waitForTimeout(wait);
      await aim(page, hand, targetToWorld(placement, { x: s.x, y: 0, z: s.z })); // target y 0 is the floor
    }
    await page.waitForFunction(() => (window as any).mrpos.answers.length > 0, null, { timeout: 60_000 });
    const answer = await page.evaluate(() => (window as any).mrpos.answers[0]);
    await page.screenshot({ path: join(OUT, "xr-after-add.png") });
    expect(answer.outcome).toBe("created");
    expect(answer.labels).toEqual(["tissue box"]);
    const { d, yaw } = atTruth(answer.beacons[0], c.truth[0]);
    expect(d, JSON.stringify({ clusters: answer.clusters, truth: c.truth, floorY, beacon: answer.beacons[0].position })).toBeLessThan(0.05);
    expect(yaw).toBeLessThan(3);
    const stored = await api<any>("GET", `/v1/beacons/${answer.beacons[0].id}`);
    expect(atTruth(stored, c.truth[0]).d).toBeLessThan(0.05);
  });

  test("the manual condition is MRNaB's gesture: press on the floor, drag to turn, release; select a beacon and do the same to move it; by controller and by hand", async () => {
    const ADMIN = process.env.MRPOS_ADMIN_TOKEN ?? "";
    const asAdmin = <T = any>(method: string, path: string, body?: unknown) => api<T>(method, path, body, ADMIN);
    for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
    const study = await asAdmin("POST", "/v1/studies", await asAdmin("GET", "/v1/studies/presets/paper"));
    const code = `X${Date.now() % 100000}`;
    await asAdmin("POST", `/v1/studies/${study.id}/participants`, { code });
    await asAdmin("POST", `/v1/studies/${study.id}/participants/${code}/consent`, { version: study.consent[0].version });
    const trial = await asAdmin("POST", `/v1/studies/${study.id}/trials`, { participant: code, condition: "manual", stage: "Stage 2", token_name: "demo-headset" });
    const manual = await launch();
    try {
      const page = await open(manual, "?emulate-xr");
      await ready(page);
      await page.click("#stage"); // the page reads the trial: its menu offers Place only
      await expect.poll(() => page.textContent("#stage-status"), { timeout: 10_000 }).toContain(`${code} · manual`);
      const { hand, centre, arrowTip } = await layMarker(page);
      const placement = placeTarget(centre, arrowTip);
      const world = (x: number, z: number) => targetToWorld(placement, { x, y: 0, z });
      await squeeze(page); // grip: Place, the condition's one mode
      await expect.poll(() => page.evaluate(() => (window as any).mrpos.mode)).toBe("hand");
      /** One gesture: the trigger pressed with the ray at ``from``, dragged to ``to``, released. */
      const gesture = async (from: [number, number], to: [number, number], input: "controllers" | "hands" = "controllers") => {
        await aim(page, hand, world(...from), input);
        await page.waitForTimeout(250);
        await trigger(page, true, input);
        for (let k = 1; k <= 4; k++) { // the drag, in steps the frame loop follows
          await aim(page, hand, world(from[0] + ((to[0] - from[0]) * k) / 4, from[1] + ((to[1] - from[1]) * k) / 4), input);
          await page.waitForTimeout(120);
        }
        await trigger(page, false, input);
      };
      await gesture([0.5, 1.0], [0.5, 2.0]); // stands at (0.5, 1), faces +z: yaw 0
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(1);
      await gesture([-0.5, 0.5], [0.5, 0.5]); // faces +x: yaw 90
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(2);
      const made = await api<any[]>("GET", "/v1/beacons");
      const first = made.find((b) => Math.abs(b.position.z - 1.0) < 0.1)!, second = made.find((b) => b !== first)!;
      expect(Math.hypot(first.position.x - 0.5, first.position.z - 1.0)).toBeLessThan(0.05);
      expect(Math.abs(yawDeg(first.rotation))).toBeLessThan(3);
      expect(Math.hypot(second.position.x + 0.5, second.position.z - 0.5)).toBeLessThan(0.05);
      expect(Math.abs(yawDeg(second.rotation) - 90)).toBeLessThan(3);
      // select the first (a press and release on it), then press where it goes, drag, release: moved
      await aim(page, hand, world(0.5, 1.0));
      await page.waitForTimeout(250);
      await trigger(page, true);
      await trigger(page, false);
      await expect.poll(() => page.textContent("#answer")).toContain("took the beacon");
      await gesture([1.0, 1.5], [0.0, 1.5]); // faces -x: yaw -90
      await expect.poll(async () => (await api<any>("GET", `/v1/beacons/${first.id}`)).version, { timeout: 10_000 }).toBe(2);
      const moved = await api<any>("GET", `/v1/beacons/${first.id}`);
      expect(Math.hypot(moved.position.x - 1.0, moved.position.z - 1.5)).toBeLessThan(0.05);
      expect(Math.abs(yawDeg(moved.rotation) + 90)).toBeLessThan(3);
      await page.screenshot({ path: join(OUT, "xr-manual-moved.png") });
      // the same with a hand: its ray and a pinch
      await page.evaluate(() => { const d = (window as any).mrposXr; d.primaryInputMode = "hand"; d.hands.right.connected = true; });
      await page.waitForTimeout(500); // the hand's input source joins, and its hit test
      await gesture([-1.0, 2.0], [-1.0, 1.0], "hands"); // faces -z: yaw 180
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(3);
      const pinched = (await api<any[]>("GET", "/v1/beacons")).find((b) => b.id !== first.id && b.id !== second.id)!;
      expect(Math.hypot(pinched.position.x + 1.0, pinched.position.z - 2.0)).toBeLessThan(0.05);
      expect(180 - Math.abs(yawDeg(pinched.rotation))).toBeLessThan(3);
      // a spoken command in the manual trial: refused, and counted as an attempt
      const form = new FormData();
      form.append("audio", new Blob([readFileSync(command("u01_enus").wav)], { type: "audio/wav" }), "say.wav");
      form.append("request", JSON.stringify({ mode: "add", pointer: [] }));
      const spoken = await fetch(`${URL_}/v1/interactions`, { method: "POST", headers: { Authorization: `Bearer ${TOKEN}` }, body: form });
      expect(spoken.status).toBe(409);
      expect((await spoken.json()).type).toBe("urn:mrpos:problem:spoken-commands-off");
      const ended = await asAdmin("POST", `/v1/trials/${trial.id}/end`);
      expect([ended.metrics.adds, ended.metrics.edits, ended.metrics.refused]).toEqual([3, 1, 1]);
      expect(ended.commands.map((c: any) => c.outcome)).toEqual(["refused"]);
      expect(ended.metrics.generation_s).toBeGreaterThan(0); // each gesture's press to release
    } finally { // a failed run leaves no trial running on the page's token
      await manual.close();
      if ((await asAdmin("GET", `/v1/trials/${trial.id}`)).running) await asAdmin("POST", `/v1/trials/${trial.id}/end`);
    }
  });
});
