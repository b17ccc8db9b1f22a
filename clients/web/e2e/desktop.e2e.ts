// The whole interaction in the desktop page: real Chromium, the shared recordings as its
// microphone, the mouse moved along their pointer traces, a real mrpos demo behind it.

import { afterEach, beforeEach, describe, expect, test } from "vitest";
import { join } from "node:path";
import type { Browser } from "playwright-core";
import {
  OUT,
  api,
  atTruth,
  beaconAt,
  clearBeacons,
  closeAll,
  command,
  joined,
  launch,
  open,
  pageWith,
  ready,
  speakPointing,
  warnings,
} from "./harness";

const browsers: Browser[] = [];
afterEach(async () => {
  for (const b of browsers.splice(0)) await b.close();
  await closeAll();
});
beforeEach(clearBeacons);

describe("the desktop page", () => {
  test("a wrong token is refused with a message that says what to do", async () => {
    const b = await launch();
    browsers.push(b);
    const page = await open(b, "", "not-a-token");
    await page.waitForSelector("#signin:not([hidden])");
    await expect.poll(() => page.textContent("#signin-error")).toMatch(/refused/);
    await page.fill("#token", process.env.MRPOS_TOKEN!);
    await page.getByRole("button", { name: "Sign in" }).click();
    await ready(page);
    expect(await page.getByRole("button", { name: "Beacon" }).isEnabled()).toBe(true);
    expect(page.url()).not.toContain("token=");
  });

  test("Add with one place: the beacon lands where pointed, facing the place", async () => {
    const c = command("u01_enus");
    const page = await pageWith(c.wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Add" }).click();
    const answer = await speakPointing(page, c);
    expect(answer.outcome).toBe("created");
    expect(answer.labels).toEqual(["tissue box"]);
    // heard in the closing silence from the draft the pause sent, and answered from it
    expect(answer.timing.ahead_s).toBeGreaterThan(0);
    const { d, yaw } = atTruth(answer.beacons[0], c.truth[0]);
    expect(d).toBeLessThan(0.05);
    expect(yaw).toBeLessThan(3);
    await expect
      .poll(() =>
        page.evaluate(
          (id) => (window as any).mrpos.drawn().beacons.some((b: any) => b.id === id),
          answer.beacons[0].id,
        ),
      )
      .toBe(true);
    await expect.poll(() => page.textContent("#answer")).toContain("tissue box");
    await page.screenshot({ path: join(OUT, "after-add.png") });
  });

  test("talk that names a place makes nothing, and the page says why", async () => {
    // "the television is broken again", said with the pointer resting on the floor in Add mode
    const c = { ...command("u01_enus"), wav: process.env.MRPOS_TALK_WAV! };
    const page = await pageWith(c.wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Add" }).click();
    const answer = await speakPointing(page, c);
    expect(answer.outcome).toBe("ignored");
    expect(answer.beacons).toEqual([]);
    expect((await api<any[]>("GET", "/v1/beacons")).length).toBe(0);
    await expect.poll(() => page.textContent("#answer .reason")).toContain("did not sound like a request for a beacon");
    await expect.poll(() => page.textContent("#answer .notes")).toContain("not taken as a place to face");
    // what was heard is printed once, in the reason, not again on a line of its own
    const text = (await page.textContent("#answer"))!;
    expect(text.split(answer.transcript).length - 1).toBe(1);
    await page.screenshot({ path: join(OUT, "talk-ignored.png") });
    await page.setViewportSize({ width: 375, height: 812 }); // a phone: the reason and notes still read
    await page.screenshot({ path: join(OUT, "talk-ignored-phone.png") });
  });

  test("Add with three places, in the order named", async () => {
    const c = command("u02_enus");
    const page = await pageWith(c.wav);
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    const answer = await speakPointing(page, c);
    expect(answer.labels).toEqual(["chair", "coffee machine", "television"]);
    answer.beacons.forEach((b: any, i: number) => {
      const { d, yaw } = atTruth(b, c.truth[i]);
      expect(d).toBeLessThan(0.05);
      expect(yaw).toBeLessThan(3);
    });
  });

  test("a place not in the room creates nothing and the page says why", async () => {
    const c = command("u17_enus"); // "make one here facing the piano"
    const before = (await api<any[]>("GET", "/v1/beacons")).length;
    const page = await pageWith(c.wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Add" }).click();
    const answer = await speakPointing(page, c);
    expect(answer.outcome).toBe("ignored");
    await expect.poll(() => page.textContent("#answer")).toContain("piano");
    expect((await api<any[]>("GET", "/v1/beacons")).length).toBe(before);
  });

  test("Edit: take a beacon, point somewhere else, name a new place", async () => {
    const {
      wav,
      commands: [take, edit],
    } = joined(["u14_enus", "u13_enus"]);
    const rest = take.pointer[take.pointer.length - 1];
    const beacon = await beaconAt(rest.x, rest.z);
    const page = await pageWith(wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Edit" }).click();
    const taken = await speakPointing(page, take);
    expect(taken.outcome).toBe("selected");
    expect(taken.beacons[0].id).toBe(beacon.id);
    await expect.poll(() => page.textContent("#mode")).toContain("new spot");
    const moved = await speakPointing(page, edit);
    expect(moved.outcome).toBe("moved");
    expect(moved.beacons[0].id).toBe(beacon.id);
    const { d, yaw } = atTruth(moved.beacons[0], edit.truth[0]);
    expect(d).toBeLessThan(0.05);
    expect(yaw).toBeLessThan(3);
  });

  test("Go: the robot drives to the beacon and the status reaches succeeded", async () => {
    const c = command("u15_enus");
    const rest = c.pointer[c.pointer.length - 1];
    const beacon = await beaconAt(rest.x, rest.z, "television");
    const [before] = await api<any[]>("GET", "/v1/robots");
    const drive = Math.hypot(before.pose.position.x - beacon.position.x, before.pose.position.z - beacon.position.z);
    const page = await pageWith(c.wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Go" }).click();
    const answer = await speakPointing(page, c);
    expect(answer.outcome).toBe("navigating");
    expect(answer.navigation.beacon_id).toBe(beacon.id);
    await page.click("#navs-box summary");
    const status = async () => (await api<any>("GET", `/v1/navigations/${answer.navigation.id}`)).status;
    await expect.poll(status, { timeout: 60_000, interval: 250 }).toBe("succeeded");
    await expect.poll(() => page.textContent("#navs li:first-child"), { timeout: 5_000 }).toContain("succeeded");
    const [robot] = await api<any[]>("GET", "/v1/robots");
    expect(
      Math.hypot(robot.pose.position.x - beacon.position.x, robot.pose.position.z - beacon.position.z),
    ).toBeLessThan(0.1);
    await page.waitForTimeout(500); // the 5 Hz robot poll draws the final pose
    // the way it drove is drawn as a trail, and three.js had nothing to warn about
    const trail = (await page.evaluate(() => (window as any).mrpos.drawn().trails))["sim-robot"];
    // a point each robot poll (5 Hz) that moved 2 cm: at 0.5 m/s about one per 10 cm; one per 25 cm holds on a busy machine
    expect(trail).toBeGreaterThanOrEqual(Math.min(40, Math.floor(drive / 0.25)));
    expect(warnings.get(page)!.filter((w) => /Buffer size too small|THREE\./.test(w))).toEqual([]);
    await page.screenshot({ path: join(OUT, "after-go.png") });
  });

  test("Delete takes the pointed beacon away, and Undo brings it back", async () => {
    const c = command("u16_enus");
    const rest = c.pointer[c.pointer.length - 1];
    const beacon = await beaconAt(rest.x, rest.z);
    const page = await pageWith(c.wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Delete" }).click();
    const answer = await speakPointing(page, c);
    expect(answer.outcome).toBe("deleted");
    expect(answer.beacons[0].id).toBe(beacon.id);
    const drawn = () =>
      page.evaluate((id) => (window as any).mrpos.drawn().beacons.some((b: any) => b.id === id), beacon.id);
    await expect.poll(drawn).toBe(false);
    await page.getByRole("button", { name: "Undo", exact: true }).click();
    await expect.poll(drawn).toBe(true);
    expect((await api<any>("GET", `/v1/beacons/${beacon.id}`)).deleted).toBe(false);
  });

  // The 200 ms figure is measured (median, p95, max) by bench/web_client.py, not asserted here: a
  // shared CI machine's scheduling would make a 200 ms assertion flaky. This checks that the change
  // is pushed to the page live, without a reload, well inside a polling client's interval.
  test("a change made through the API by another client appears live", async () => {
    const page = await pageWith();
    const t0 = Date.now();
    const beacon = await beaconAt(-2.5, -2.5, "water bottle");
    await page.waitForFunction((id) => (window as any).mrpos.drawn().beacons.some((b: any) => b.id === id), beacon.id, {
      polling: 10,
    });
    expect(Date.now() - t0).toBeLessThan(1000);
  });

  test("time travel shows the scene as it was after an earlier event", async () => {
    const page = await pageWith();
    const before = await api<any>("GET", "/v1/state");
    const extra = await beaconAt(2.5, -2.5);
    await page.waitForFunction((id) => (window as any).mrpos.drawn().beacons.some((b: any) => b.id === id), extra.id);
    await page.click("#history-box summary");
    await page.$eval(
      "#travel",
      (el: HTMLInputElement, seq) => {
        el.value = String(seq);
        el.dispatchEvent(new Event("input"));
      },
      before.seq,
    );
    await expect
      .poll(() => page.evaluate(() => (window as any).mrpos.drawn().beacons.length))
      .toBe(before.beacons.length);
    await page.getByRole("button", { name: "Live" }).click();
    await expect
      .poll(() => page.evaluate((id) => (window as any).mrpos.drawn().beacons.some((b: any) => b.id === id), extra.id))
      .toBe(true);
  });
});
