// The scene as a roboticist reads it: legible tags, the robot beside the marker, a camera that
// orbits, pans, zooms and has top and reset views while pointing keeps working, an inspector
// with a beacon's pose in the map frame, and no accessibility violation (axe-core).

import { afterEach, beforeEach, describe, expect, test } from "vitest";
import { join } from "node:path";
import type { Page } from "playwright-core";
import {
  OUT,
  URL_,
  api,
  atTruth,
  axeViolations,
  beaconAt,
  clearBeacons,
  closeAll,
  command,
  launch,
  open,
  pageWith,
  speakPointing,
} from "./harness";

afterEach(closeAll);
beforeEach(clearBeacons);

const m = (page: Page) => ({
  tags: () => page.evaluate(() => (window as any).mrpos.tags()),
  camera: () => page.evaluate(() => (window as any).mrpos.camera()),
});

function overlapping(rects: { text: string; x0: number; x1: number; y0: number; y1: number }[]): string[] {
  const out: string[] = [];
  rects.forEach((a, i) =>
    rects.slice(i + 1).forEach((b) => {
      if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) out.push(`${a.text} / ${b.text}`);
    }),
  );
  return out;
}

/** How many pixels of a screenshot are near white (the browser decodes it). */
function brightPixels(page: Page, png: Buffer): Promise<number> {
  return page.evaluate(
    async (src) => {
      const img = new Image();
      img.src = src;
      await img.decode();
      const c = new OffscreenCanvas(img.width, img.height),
        ctx = c.getContext("2d")!;
      ctx.drawImage(img, 0, 0);
      const d = ctx.getImageData(0, 0, img.width, img.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (Math.min(d[i], d[i + 1], d[i + 2]) > 180) n++;
      return n;
    },
    `data:image/png;base64,${png.toString("base64")}`,
  );
}

describe("legibility", () => {
  test("the first screen says what to do; no two tags overlap in the demo room, with beacons", async () => {
    for (const [x, z, l] of [
      [-1.2, 1.8, "tissue box"],
      [1.0, 2.2, "chair"],
      [-1.6, 0.9, "water bottle"],
      [0.2, -0.8, "television"],
    ] as const) {
      await beaconAt(x, z, l);
    }
    const page = await pageWith();
    expect(await page.textContent("#mode")).toMatch(/press Beacon \(B\)/);
    await expect.poll(async () => (await m(page).tags()).length).toBeGreaterThanOrEqual(6 + 4); // the demo room's six places, four beacons
    await page.waitForTimeout(300);
    const tags = await m(page).tags();
    expect(overlapping(tags)).toEqual([]);
    // and each is drawn where it was placed: its letters are the only near-white pixels there
    for (const t of tags.filter((t: any) => t.x0 > 380)) {
      // right of the menu
      const clip = { x: t.x0, y: t.y0, width: t.x1 - t.x0, height: t.y1 - t.y0 };
      expect(await brightPixels(page, await page.screenshot({ clip })), t.text).toBeGreaterThan(15);
    }
    // the robot waits beside the printed marker, not on it
    const [robot] = await api<any[]>("GET", "/v1/robots");
    expect(Math.hypot(robot.pose.position.x, robot.pose.position.z)).toBeGreaterThan(0.5);
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    // the mode one is in is drawn as chosen, not dimmed as unavailable
    const add = page.locator('#menu button[data-b="Add"]');
    expect(await add.getAttribute("aria-pressed")).toBe("true");
    expect(await add.evaluate((el) => getComputedStyle(el).opacity)).toBe("1");
    await page.screenshot({ path: join(OUT, "scene-desktop.png") });
    await page.setViewportSize({ width: 375, height: 812 });
    await page.waitForTimeout(300);
    await page.screenshot({ path: join(OUT, "scene-phone.png") });
  });
});

describe("the camera", () => {
  test("orbits, zooms, has top and reset views, and pointing still lands where the mouse is", async () => {
    const c = command("u01_enus");
    const page = await pageWith(c.wav);
    const home = await m(page).camera();
    // orbit: drag on the canvas; zoom: the wheel
    await page.mouse.move(900, 500);
    await page.mouse.down();
    await page.mouse.move(700, 450, { steps: 8 });
    await page.mouse.up();
    await page.mouse.wheel(0, -300);
    await page.waitForTimeout(200);
    const moved = await m(page).camera();
    expect(Math.hypot(moved.x - home.x, moved.y - home.y, moved.z - home.z)).toBeGreaterThan(0.5);
    // the page must still put the beacon under the mouse on this new view
    await page.keyboard.press("b");
    await page.keyboard.press("a");
    const answer = await speakPointing(page, c);
    expect(answer.outcome).toBe("created");
    const { d } = atTruth(answer.beacons[0], c.truth[0]);
    expect(d).toBeLessThan(0.05);
    await page.getByRole("button", { name: "Top view" }).click();
    const top = await m(page).camera();
    expect(top.y).toBeGreaterThan(7.9);
    await page.waitForTimeout(200);
    expect(overlapping(await m(page).tags())).toEqual([]); // tags climb the screen's up, seen from above too
    await page.screenshot({ path: join(OUT, "scene-top-view.png") });
    await page.getByRole("button", { name: "Reset view" }).click();
    const back = await m(page).camera();
    expect(Math.hypot(back.x - home.x, back.y - home.y, back.z - home.z)).toBeLessThan(1e-6);
  });
});

describe("the robot's map and plan", () => {
  test("the map is drawn on the floor, the planned path as a line, both toggleable", async () => {
    const page = await pageWith();
    await expect
      .poll(() => page.evaluate(() => (window as any).mrpos.maps["sim-robot"]?.cells ?? 0), { timeout: 20_000 })
      .toBe(150 * 140);
    // a goal behind the stool: the plan bends round it
    const [robot] = await api<any[]>("GET", "/v1/robots");
    const far = robot.pose.position.z > 1 ? { x: 0.2, z: -1.0 } : { x: -0.6, z: 2.2 };
    const beacon = await beaconAt(far.x, far.z, "flower pot");
    const nav = await api<any>("POST", `/v1/beacons/${beacon.id}/go`);
    await expect
      .poll(() => page.evaluate(() => (window as any).mrpos.pathPoints("sim-robot")), { timeout: 20_000 })
      .toBeGreaterThanOrEqual(2);
    await page.waitForTimeout(400);
    await page.screenshot({ path: join(OUT, "map-and-path.png") });
    await page.setViewportSize({ width: 375, height: 812 });
    await page.getByRole("button", { name: "Top view" }).click();
    await page.waitForTimeout(300);
    await page.screenshot({ path: join(OUT, "map-and-path-phone.png") });
    await page.setViewportSize({ width: 1280, height: 800 });
    await page.getByLabel("map").uncheck();
    await page.getByLabel("path").uncheck();
    expect((await page.evaluate(() => (window as any).mrpos.drawn())).layers).toEqual({ map: false, path: false });
    const status = async () => (await api<any>("GET", `/v1/navigations/${nav.id}`)).status;
    await expect.poll(status, { timeout: 60_000, interval: 250 }).toBe("succeeded");
  });
});

describe("what a frame costs", () => {
  test("on a software renderer: no multisampling, and twenty beacons with their places in a handful of draws", async () => {
    for (let i = 0; i < 20; i++) await beaconAt(-2 + (i % 5) * 0.8, -1 + Math.floor(i / 5) * 0.8, "chair");
    const page = await pageWith();
    await expect.poll(async () => (await page.evaluate(() => (window as any).mrpos.drawn())).beacons.length).toBe(20);
    await page.waitForTimeout(300);
    const stats = await page.evaluate(() => (window as any).mrpos.renderStats());
    expect(stats.renderer).toMatch(/SwiftShader/i); // this harness runs Chromium's software GL
    expect(stats.antialias).toBe(false);
    // all beacons one draw, all pins one, names page elements: the robot, its trail, map and plan stay a few more
    expect(stats.calls).toBeLessThan(20);
  });
});

describe("the inspector", () => {
  test("a clicked beacon shows its fields, its pose in the map frame, and a PoseStamped to copy", async () => {
    const b = await beaconAt(1.0, 2.0, "chair"); // faces the chair at (1.5, 3.0)
    const page = await pageWith();
    const px = await page.evaluate((p) => (window as any).mrpos.project(p), { x: 1.0, y: 0.03, z: 2.0 });
    await page.mouse.click(px.x, px.y);
    const box = page.locator("#inspector");
    await expect.poll(() => box.textContent()).toContain(b.id);
    const text = (await box.textContent())!;
    expect(text).toContain("Beacon facing chair");
    expect(text).toMatch(/x 1\.000, z 2\.000/);
    expect(text).toMatch(/x 2\.000, y -1\.000/); // map = target in ROS axes: (z, −x)
    const yaml = (await box.locator("pre").textContent())!;
    expect(yaml).toMatch(/^header:\n {2}frame_id: map\npose:\n {2}position: \{x: 2, y: -1, z: 0\}/);
    await page.screenshot({ path: join(OUT, "inspector.png") });
    expect(await axeViolations(page), "the open inspector").toEqual([]);
  });

  test("Tab on the focused scene goes through places, beacons and the robot", async () => {
    await beaconAt(1.0, 2.0, "chair");
    const page = await pageWith();
    await page.focus("#scene");
    const seen = new Set<string>();
    for (let i = 0; i < 12; i++) {
      await page.keyboard.press("Tab");
      seen.add((await page.locator("#inspector h2").textContent()) ?? "");
    }
    expect([...seen].some((t) => t.startsWith("Place"))).toBe(true);
    expect([...seen].some((t) => t.startsWith("Beacon facing chair"))).toBe(true);
    expect([...seen].some((t) => t.startsWith("Robot sim-robot"))).toBe(true);
  });
});

describe("the API docs", () => {
  test("/docs renders from this server's own files, under its policy, with no request elsewhere", async () => {
    const browser = await launch();
    try {
      const page = await open(browser, "docs");
      const elsewhere: string[] = [];
      page.on("request", (r) => {
        if (!r.url().startsWith(URL_)) elsewhere.push(r.url());
      });
      await page.reload();
      await expect.poll(() => page.locator(".opblock").count(), { timeout: 20_000 }).toBeGreaterThan(20);
      await page.screenshot({ path: `${OUT}/docs.png` });
      expect(elsewhere).toEqual([]);
    } finally {
      await browser.close();
    }
  });
});

describe("accessibility", () => {
  test("axe-core finds no violation of any impact, signed in, at desktop and phone size", async () => {
    const page = await pageWith();
    await page.getByRole("button", { name: "Beacon" }).click();
    await page.click("#history-box summary");
    for (const viewport of [
      { width: 1280, height: 800 },
      { width: 375, height: 812 },
    ]) {
      await page.setViewportSize(viewport);
      expect(await axeViolations(page), `${viewport.width}x${viewport.height}`).toEqual([]);
    }
  });
});
