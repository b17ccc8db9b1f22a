// WebXR immersive-ar on an emulated Meta Quest 3 (IWER, in the test build): the marker is laid on
// the floor by pointing the controller at its centre and its arrow, then the controller's ray is
// moved along a shared trace while the fake microphone says the command.

import { afterAll, beforeAll, describe, expect, test } from "vitest";
import { join } from "node:path";
import type { Browser, Page } from "playwright-core";
import { OUT, api, atTruth, joined, launch, open, ready } from "./harness";
import { placeTarget, targetToWorld, type Vec3 } from "../src/frames";

let browser: Browser;
beforeAll(async () => {
  for (const b of await api<any[]>("GET", "/v1/beacons")) await api("DELETE", `/v1/beacons/${b.id}`);
});
afterAll(async () => { await browser?.close(); });

/** Point the right controller's ray at ``at`` on the floor, from a hand held at ``hand``. */
async function aim(page: Page, hand: Vec3, at: Vec3): Promise<void> {
  await page.evaluate(({ hand, at }) => {
    const d = { x: at.x - hand.x, y: at.y - hand.y, z: at.z - hand.z };
    const n = Math.hypot(d.x, d.y, d.z);
    const b = { x: d.x / n, y: d.y / n, z: d.z / n };
    // the shortest rotation taking the ray's -z onto b
    const a = { x: 0, y: 0, z: -1 };
    const cross = { x: a.y * b.z - a.z * b.y, y: a.z * b.x - a.x * b.z, z: a.x * b.y - a.y * b.x };
    const w = 1 + (a.x * b.x + a.y * b.y + a.z * b.z);
    const m = Math.hypot(cross.x, cross.y, cross.z, w);
    const c = (window as any).mrposXr.controllers.right;
    c.position.set(hand.x, hand.y, hand.z);
    c.quaternion.set(cross.x / m, cross.y / m, cross.z / m, w / m);
  }, { hand, at });
}

async function pull(page: Page): Promise<void> {
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("trigger", 1));
  await page.waitForTimeout(150);
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("trigger", 0));
  await page.waitForTimeout(150);
}

describe("immersive-ar (emulated Quest 3)", () => {
  test("calibrate on the marker, point the controller along the trace, and the beacon lands at the truth", async () => {
    // 10 s of silence first: time to enter AR and lay the marker before the command is heard
    const { wav, commands: [c] } = joined(["u01_enus"], 10);
    browser = await launch(wav);
    const page = await open(browser, "?emulate-xr");
    await ready(page);
    const enter = page.getByRole("button", { name: "Enter AR" });
    await enter.waitFor();
    await enter.click();
    await page.waitForFunction(() => (window as any).mrpos.xr?.session != null, null, { timeout: 20_000 });

    // The printed marker lies at (0.4, floor, -1.5) in the headset's space, its arrow toward +x;
    // the synthetic room's floor is wherever its hit test says.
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

    // grip: the next mode, Add
    await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("squeeze", 1));
    await page.waitForTimeout(150);
    await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("squeeze", 0));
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
});
