// WebXR immersive-ar on an emulated Meta Quest 3 (IWER, in the test build): the marker is laid on
// the floor by pointing the controller at its centre and its arrow, then the controller's ray is
// moved along a shared trace while the fake microphone says the command.

import { afterAll, beforeAll, describe, expect, test } from "vitest";
import { join } from "node:path";
import type { Browser } from "playwright-core";
import { api, atTruth, joined, launch, open, OUT, ready, spokenAdd, yawDeg } from "./harness";
import { aim, drag, layMarker, squeeze, trigger, type Input } from "./xr-input";
import { placeTarget, targetToWorld } from "../src/frames";

let browser: Browser;
beforeAll(async () => {
  for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
});
afterAll(async () => {
  await browser?.close();
});

describe("immersive-ar (emulated Quest 3)", () => {
  test("calibrate on the marker, point the controller along the trace, and the beacon lands at the truth", async () => {
    // 10 s of silence first: time to enter AR and lay the marker before the command is heard
    const {
      wav,
      commands: [c],
    } = joined(["u01_enus"], 10);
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
    expect(
      d,
      JSON.stringify({ clusters: answer.clusters, truth: c.truth, floorY, beacon: answer.beacons[0].position }),
    ).toBeLessThan(0.05);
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
    await asAdmin("POST", `/v1/studies/${study.id}/participants/${code}/consent`, {
      version: study.consent[0].version,
    });
    const trial = await asAdmin("POST", `/v1/studies/${study.id}/trials`, {
      participant: code,
      condition: "manual",
      stage: "Stage 2",
      token_name: "demo-headset",
    });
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
      const gesture = (from: [number, number], to: [number, number], input: Input = "controllers") =>
        drag(page, hand, world, from, to, input);
      await gesture([0.5, 1.0], [0.5, 2.0]); // stands at (0.5, 1), faces +z: yaw 0
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(1);
      await gesture([-0.5, 0.5], [0.5, 0.5]); // faces +x: yaw 90
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(2);
      const made = await api<any[]>("GET", "/v1/beacons");
      const first = made.find((b) => Math.abs(b.position.z - 1.0) < 0.1)!,
        second = made.find((b) => b !== first)!;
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
      await expect
        .poll(async () => (await api<any>("GET", `/v1/beacons/${first.id}`)).version, { timeout: 10_000 })
        .toBe(2);
      const moved = await api<any>("GET", `/v1/beacons/${first.id}`);
      expect(Math.hypot(moved.position.x - 1.0, moved.position.z - 1.5)).toBeLessThan(0.05);
      expect(Math.abs(yawDeg(moved.rotation) + 90)).toBeLessThan(3);
      await page.screenshot({ path: join(OUT, "xr-manual-moved.png") });
      // the same with a hand: its ray and a pinch
      await page.evaluate(() => {
        const d = (window as any).mrposXr;
        d.primaryInputMode = "hand";
        d.hands.right.connected = true;
      });
      await page.waitForTimeout(500); // the hand's input source joins, and its hit test
      await gesture([-1.0, 2.0], [-1.0, 1.0], "hands"); // faces -z: yaw 180
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(3);
      const pinched = (await api<any[]>("GET", "/v1/beacons")).find((b) => b.id !== first.id && b.id !== second.id)!;
      expect(Math.hypot(pinched.position.x + 1.0, pinched.position.z - 2.0)).toBeLessThan(0.05);
      expect(180 - Math.abs(yawDeg(pinched.rotation))).toBeLessThan(3);
      // a spoken command in the manual trial: refused, and counted as an attempt
      const spoken = await spokenAdd();
      expect(spoken.status).toBe(409);
      expect((await spoken.json()).type).toBe("urn:mrpos:problem:spoken-commands-off");
      const ended = await asAdmin("POST", `/v1/trials/${trial.id}/end`);
      expect([ended.metrics.adds, ended.metrics.edits, ended.metrics.refused]).toEqual([3, 1, 1]);
      expect(ended.commands.map((c: any) => c.outcome)).toEqual(["refused"]);
      expect(ended.metrics.generation_s).toBeGreaterThan(0); // each gesture's press to release
    } finally {
      // a failed run leaves no trial running on the page's token
      await manual.close();
      if ((await asAdmin("GET", `/v1/trials/${trial.id}`)).running) await asAdmin("POST", `/v1/trials/${trial.id}/end`);
    }
  });
});
