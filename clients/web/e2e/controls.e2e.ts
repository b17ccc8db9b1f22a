// Every control by mouse, keyboard and phone: short commands, the Talk button held with a mouse,
// Space held through a pause, Space on a focused button, arrow-key pointing, the phone's bottom
// sheet, and History's undo — in real Chromium against a real mrpos demo.

import { afterEach, beforeEach, describe, expect, test } from "vitest";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { decodeWav } from "../src/wav";
import { OUT, api, beaconAt, clearBeacons, closeAll, hooks, joined, pageWith } from "./harness";

afterEach(closeAll);
beforeEach(clearBeacons);

const seconds = (wav: string) => {
  const w = decodeWav(readFileSync(wav).buffer as ArrayBuffer);
  return w.samples.length / w.rate;
};
const pointer = (page: Page) => page.evaluate(() => (window as any).mrpos.pointer());
const live = async (beaconId: string) => (await api<any[]>("GET", "/v1/beacons")).some((b) => b.id === beaconId);
const lastAnswer = (page: Page) =>
  page.evaluate(() => {
    const m = (window as any).mrpos;
    return m.answers[m.answers.length - 1];
  });

/** The mouse on the floor at ``spot`` (target frame). */
async function aimAt(page: Page, spot: { x: number; z: number }): Promise<void> {
  const px = await page.evaluate((p) => (window as any).mrpos.project(p), { x: spot.x, y: 0, z: spot.z });
  await page.mouse.move(px.x, px.y);
}

async function answerAfter(page: Page, before: number) {
  await page.waitForFunction((n) => (window as any).mrpos.answers.length > n, before, { timeout: 60_000 });
  return lastAnswer(page);
}

describe("short commands", () => {
  test("a crisp 'go' of about 0.2 s is heard and sends the robot", async () => {
    const wav = process.env.MRPOS_GO_WAV!;
    const beacon = await beaconAt(0.8, 1.2, "television");
    const page = await pageWith(wav); // 2.5 s of silence, then the word
    await page.keyboard.press("b");
    await page.keyboard.press("g");
    await aimAt(page, { x: 0.8, z: 1.2 });
    const answer = await answerAfter(page, 0);
    expect(await page.textContent("#voice")).not.toContain("too short");
    expect(answer.outcome).toBe("navigating");
    expect(answer.navigation.beacon_id).toBe(beacon.id);
  });
});

describe("the Talk button and Space", () => {
  test("Talk held with the mouse: the beacon lands on the spot clicked, not where the mouse crossed the floor", async () => {
    const { wav } = joined(["u01_enus"]); // 2.5 s of silence, "make one here facing the tissue box"
    const page = await pageWith(wav);
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.getByRole("button", { name: "Add" }).click();
    const spot = { x: 0.6, y: 0, z: 1.4 };
    await aimAt(page, spot);
    await page.mouse.down(); // a click on the floor pins the spot: the way to the button passes over the floor
    await page.mouse.up();
    const talk = await page.getByRole("button", { name: "Talk" }).boundingBox();
    await page.mouse.move(talk!.x + talk!.width / 2, talk!.y + talk!.height / 2, { steps: 5 }); // across the panel
    const before = (await hooks(page)).answers;
    await page.mouse.down();
    await page.waitForTimeout(seconds(wav) * 1000);
    await page.mouse.up();
    const answer = await answerAfter(page, before);
    expect(answer.outcome).toBe("created");
    expect(Math.hypot(answer.beacons[0].position.x - spot.x, answer.beacons[0].position.z - spot.z)).toBeLessThan(0.05);
  });

  test("Space held through a pause keeps one command open until it is released", async () => {
    // "make one here", 1.2 s of silence, "facing the television": without the hold the pause ends it
    const wav = process.env.MRPOS_PAUSE_WAV!;
    const page = await pageWith(wav);
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    await aimAt(page, { x: -0.4, z: 1.0 });
    const before = (await hooks(page)).answers;
    await page.keyboard.down(" ");
    await page.waitForTimeout(seconds(wav) * 1000 + 300);
    const during = await page.evaluate(() =>
      (window as any).mrpos.answers.map((a: any) => `${a.outcome} '${a.transcript}'`),
    );
    expect(during.length, during.join("; ")).toBe(before); // nothing was sent while the key was down
    await page.keyboard.up(" ");
    const answer = await answerAfter(page, before);
    expect(answer.outcome, `${answer.transcript}: ${answer.reason}`).toBe("created");
    expect(answer.labels).toEqual(["television"]);
  });

  test("a request misheard as talk acts when Space is held, and the answer says how it was weighed", async () => {
    // "place be confessing the tissue box please": the grammar reads talk, the request model a request
    const wav = process.env.MRPOS_MISHEARD_WAV!;
    const page = await pageWith(wav);
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    await aimAt(page, { x: 0.4, z: 1.2 });
    const before = (await hooks(page)).answers;
    await page.keyboard.down(" ");
    await page.waitForTimeout(seconds(wav) * 1000 + 300);
    await page.keyboard.up(" ");
    const answer = await answerAfter(page, before);
    expect(answer.outcome, `${answer.transcript}: ${answer.reason} ${answer.notes.join("; ")}`).toBe("created");
    expect(answer.labels).toEqual(["tissue box"]);
    expect(answer.notes.join(" ")).toMatch(/as a request: p = [0-9.]+, Talk held/);
    expect(answer.notes.join(" ")).not.toContain("not taken as a place to face");
    await expect.poll(() => page.textContent("#answer .notes")).toContain("acted on as a request");
    await page.screenshot({ path: join(OUT, "misheard-held.png") });
  });

  test("Space on a button reached with Tab presses it and does not start the microphone", async () => {
    const page = await pageWith();
    for (let i = 0; i < 10; i++) {
      await page.keyboard.press("Tab");
      if (await page.evaluate(() => (document.activeElement as HTMLElement)?.dataset?.b === "Beacon")) break;
    }
    expect(await page.evaluate(() => (document.activeElement as HTMLElement).dataset.b)).toBe("Beacon");
    await page.keyboard.press(" ");
    await expect.poll(async () => (await hooks(page)).mode).toBe("menu");
    expect((await hooks(page)).speaking).toBe(false);
    expect(await page.textContent("#voice")).toBe("microphone off");
  });
});

describe("keyboard only", () => {
  test("arrow keys move the floor cursor (Shift for fine steps) and a command lands on it", async () => {
    const { wav } = joined(["u01_enus"]);
    const page = await pageWith(wav);
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    // the preview shows at once, before any mouse move
    expect(await page.evaluate(() => (window as any).mrpos.candidate())).toBe(true);
    const start = await pointer(page);
    await page.keyboard.press("ArrowRight");
    await page.keyboard.press("ArrowUp");
    await page.keyboard.press("Shift+ArrowUp");
    const moved = await pointer(page);
    expect(Math.hypot(moved.x - start.x, moved.z - start.z)).toBeGreaterThan(0.1);
    expect(Math.hypot(moved.x - start.x, moved.z - start.z)).toBeLessThan(0.17); // 0.1 right, 0.12 up
    const answer = await answerAfter(page, 0); // the mouse never moved
    expect(answer.outcome).toBe("created");
    expect(Math.hypot(answer.beacons[0].position.x - moved.x, answer.beacons[0].position.z - moved.z)).toBeLessThan(
      0.02,
    );
  });

  test("in Go, Tab picks a beacon at once and a spoken go sends the robot to it", async () => {
    await beaconAt(-0.6, 0.4, "chair"); // the picks in Go are beacons only, not the room's places first
    const target = await beaconAt(0.9, 1.3, "television");
    const { wav } = joined(["u15_enus"], 4.0); // "go", after time to pick
    const page = await pageWith(wav);
    await page.keyboard.press("b");
    await page.keyboard.press("g");
    await page.focus("#scene");
    let presses = 0;
    while (!(await page.textContent("#inspector"))?.includes(target.id) && presses < 2) {
      await page.keyboard.press("Tab");
      presses++;
    }
    expect(presses).toBeLessThanOrEqual(2); // two beacons, two presses at most: no places, no robots between
    await expect.poll(() => page.textContent("#inspector")).toContain(target.id);
    const answer = await answerAfter(page, 0); // the mouse never moved: the pick says which beacon
    expect(answer.outcome, `${answer.transcript}: ${answer.reason}`).toBe("navigating");
    expect(answer.beacons[0].id).toBe(target.id);
    expect(answer.navigation.beacon_id).toBe(target.id);
    // stopped where it stands: the robot parked on a beacon's spot would take the taps of later tests
    await api("POST", `/v1/navigations/${answer.navigation.id}/cancel`);
  });
});

describe("the phone", () => {
  test("the panel is a bottom sheet that leaves the scene at least 70 % and folds away", async () => {
    const page = await pageWith(undefined, { width: 375, height: 812 });
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.click("#history-box summary");
    const sheet = (await page.locator("#overlay").boundingBox())!;
    expect(sheet.height / 812).toBeLessThanOrEqual(0.3);
    expect(sheet.y + sheet.height).toBeGreaterThan(800); // at the bottom
    await page.screenshot({ path: join(OUT, "phone-menu-open.png") });
    await page.getByRole("button", { name: "Hide menu" }).click();
    const folded = (await page.locator("#overlay").boundingBox())!;
    expect(folded.height).toBeLessThan(60);
    await page.getByRole("button", { name: "Show menu" }).click();
    expect((await page.locator("#overlay").boundingBox())!.height).toBeGreaterThan(folded.height);
  });
});

describe("touch", () => {
  test("on a phone a tap on the floor points there, and a tap on a beacon inspects it", async () => {
    const beacon = await beaconAt(0.9, 1.6, "chair");
    // the robot an earlier test sent and canceled stops where it stands: a tap must meet the beacon,
    // not the robot driving over it
    const driving = "/v1/navigations?status=requested&status=accepted&status=active";
    await expect.poll(async () => (await api<any[]>("GET", driving)).length, { timeout: 15_000 }).toBe(0);
    const page = await pageWith(undefined, { width: 375, height: 812 }, true);
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    const spot = { x: -0.5, y: 0, z: 0.8 };
    const px = await page.evaluate((p) => (window as any).mrpos.project(p), spot);
    await page.touchscreen.tap(px.x, px.y);
    const at = await pointer(page);
    expect(Math.hypot(at.x - spot.x, at.z - spot.z)).toBeLessThan(0.05);
    const on = await page.evaluate((p) => (window as any).mrpos.project(p), { x: 0.9, y: 0.03, z: 1.6 });
    await page.touchscreen.tap(on.x, on.y);
    await expect.poll(() => page.textContent("#inspector")).toContain(beacon.id);
  });
});

describe("fleet", () => {
  test("Go picks a robot, and a route built by clicking beacons drives through them in order", async () => {
    const stops = [
      await beaconAt(0.6, 0.6, "chair"),
      await beaconAt(1.2, 1.0, "television"),
      await beaconAt(0.4, 1.4, "chair"),
    ];
    const page = await pageWith();
    const [robot] = await api<any[]>("GET", "/v1/robots");
    // every robot reporting a pose is offered, after the server's rule
    await expect
      .poll(() => page.$$eval("#go-robot option", (os) => os.map((o) => (o as HTMLOptionElement).value)))
      .toEqual(["", robot.robot_id]);
    await page.selectOption("#go-robot", robot.robot_id);
    await page.click("#navs-box summary");
    for (const b of stops) {
      // a click on each beacon inspects it; the inspector adds it to the route
      const at = await page.evaluate((p) => (window as any).mrpos.project(p), {
        x: b.position.x,
        y: 0.03,
        z: b.position.z,
      });
      await page.mouse.click(at.x, at.y);
      await expect.poll(() => page.textContent("#inspector")).toContain(b.id);
      expect(await page.textContent("#inspector")).toContain(`Go: ${robot.robot_id}`);
      await page.getByRole("button", { name: "Add to route" }).click();
    }
    expect(await page.$$eval("#route-stops li", (li) => li.length)).toBe(3);
    const routes = () => page.evaluate(() => (window as any).mrpos.drawn().routes);
    expect(await routes()).toEqual({ builder: 3 }); // the route being built is drawn on the floor
    await page.getByRole("button", { name: "Drive route" }).click();
    await expect.poll(() => page.textContent("#answer")).toContain("route of 3 stops");
    const [nav] = await api<any[]>("GET", "/v1/navigations?limit=1");
    expect(nav.robot_id).toBe(robot.robot_id);
    expect(nav.waypoints.map((w: any) => w.beacon_id)).toEqual(stops.map((b) => b.id));
    await expect
      .poll(() => page.textContent("#navs li:first-child"), { timeout: 10_000 })
      .toMatch(/route of 3 stops.*(stop \d of 3|succeeded)/);
    expect((await routes())[nav.id]).toBe(3); // and the one being driven, until it ends
    await page.screenshot({ path: join(OUT, "route.png") });
    const status = async () => (await api<any>("GET", `/v1/navigations/${nav.id}`)).status;
    await expect.poll(status, { timeout: 60_000, interval: 250 }).toBe("succeeded");
    await expect.poll(async () => (await routes())[nav.id]).toBeUndefined();
  });
});

describe("History", () => {
  test("names who did what, answers an undo, and U takes back that undo, not an older change", async () => {
    const page = await pageWith();
    const a = await beaconAt(-1.5, 2.0, "chair");
    const b = await beaconAt(1.5, 2.0, "chair");
    await page.click("#history-box summary");
    await expect.poll(() => page.textContent("#history")).toContain(b.id ? "BeaconCreated" : "");
    const history = (await page.textContent("#history"))!;
    expect(history).not.toContain("[object Object]");
    expect(history).toMatch(/demo-headset \(headset\): BeaconCreated → chair/);
    // the slider's knob sits at the right end while it says "now"
    expect(await page.$eval("#travel", (el: HTMLInputElement) => el.value === el.max)).toBe(true);
    const events = await api<any>("GET", "/v1/events?after=0&limit=1000");
    const createdA = events.events.find((e: any) => e.type === "BeaconCreated" && e.stream_id === a.id);
    await page.getByRole("button", { name: `Undo event ${createdA.seq}`, exact: true }).click();
    await expect.poll(() => page.textContent("#answer")).toContain(`undone: event ${createdA.seq}`);
    expect(await live(a.id)).toBe(false);
    await page.keyboard.press("u"); // takes back the History undo: a is back, b untouched
    await expect.poll(() => live(a.id)).toBe(true);
    expect(await live(b.id)).toBe(true);
  });

  test("undoing a place's creation while beacons face it asks first", async () => {
    const page = await pageWith();
    const name = `stool ${Math.random()
      .toString(36)
      .replace(/[^a-z]/g, "")
      .slice(0, 6)}`;
    const stool = await api<any>("POST", "/v1/labels", { name, position: { x: 2.5, y: 0, z: 2.5 } });
    await beaconAt(1.5, 1.5, name);
    const events = await api<any>("GET", `/v1/events?after=${(await api<any>("GET", "/v1/state")).seq - 5}`);
    const created = events.events.find((e: any) => e.stream_id === stool.id && e.type === "LabelCreated");
    await page.click("#history-box summary");
    const undo = page.getByRole("button", { name: `Undo event ${created.seq}`, exact: true });
    await undo.click();
    await expect.poll(() => page.textContent("#answer")).toMatch(new RegExp(`deletes “${name}”, which 1 beacon faces`));
    const exists = async () => (await api<any[]>("GET", "/v1/labels")).some((l) => l.id === stool.id);
    expect(await exists()).toBe(true); // nothing happened yet
    await undo.click();
    await expect.poll(exists).toBe(false);
    // the beacon that faced it says so, instead of "→ ?"
    await expect
      .poll(() => page.evaluate(() => (window as any).mrpos.tags().map((t: any) => t.text)))
      .toContain("→ (deleted place)");
  });
});
