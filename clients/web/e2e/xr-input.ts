// The emulated Quest 3's inputs (IWER, the test build's window.mrposXr), as the end-to-end specs
// drive them: the right controller's ray or the right hand's, its trigger or pinch, its grip, and
// laying the printed marker on the floor.

import { expect } from "vitest";
import type { Page } from "playwright-core";
import type { Vec3 } from "../src/frames";

export type Input = "controllers" | "hands";

/** Point the right controller's ray (or the right hand's) at ``at`` on the floor, from a hand held at ``hand``. */
export async function aim(page: Page, hand: Vec3, at: Vec3, input: Input = "controllers"): Promise<void> {
  await page.evaluate(
    ({ hand, at, input }) => {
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
    },
    { hand, at, input },
  );
}

export async function pull(page: Page): Promise<void> {
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("trigger", 1));
  await page.waitForTimeout(150);
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("trigger", 0));
  await page.waitForTimeout(150);
}

/** Enters AR and lays the printed marker, which lies at (0.4, floor, -1.5) in the headset's
 * space with its arrow toward +x, by pointing the controller at its centre and its arrow. */
export async function layMarker(page: Page): Promise<{ hand: Vec3; centre: Vec3; arrowTip: Vec3; floorY: number }> {
  const enter = page.getByRole("button", { name: "Enter AR" });
  await enter.waitFor();
  await enter.click();
  await page.waitForFunction(() => (window as any).mrpos.xr?.session != null, null, { timeout: 20_000 });
  // the synthetic room's floor is wherever its hit test says
  const hand = { x: 0.1, y: 1.2, z: -0.3 };
  await aim(page, hand, { x: 0.4, y: 0, z: -1.5 });
  await page.waitForTimeout(300);
  const floorY = await page.evaluate(() => (window as any).mrpos.xr.worldHit?.y ?? 0);
  const centre = { x: 0.4, y: floorY, z: -1.5 },
    arrowTip = { x: 0.7, y: floorY, z: -1.5 };
  await aim(page, hand, centre);
  await page.waitForTimeout(300);
  await pull(page);
  await expect.poll(() => page.evaluate(() => (window as any).mrpos.xr.step)).toBe("arrow");
  await aim(page, hand, arrowTip);
  await page.waitForTimeout(300);
  await pull(page);
  const why = await page.evaluate(() => ({
    voice: document.getElementById("voice")!.textContent,
    hit: (window as any).mrpos.xr.worldHit,
  }));
  await expect
    .poll(() => page.evaluate(() => (window as any).mrpos.xr.step), { message: JSON.stringify(why) })
    .toBe("ready");
  return { hand, centre, arrowTip, floorY };
}

/** The trigger held (or released), or the hand's pinch: the ray's floor point is where it acts. */
export async function trigger(page: Page, down: boolean, input: Input = "controllers"): Promise<void> {
  await page.evaluate(
    ({ v, input }) => {
      const right = (window as any).mrposXr[input].right;
      if (input === "hands") right.updatePinchValue(v);
      else right.updateButtonValue("trigger", v);
    },
    { v: down ? 1 : 0, input },
  );
  await page.waitForTimeout(200);
}

export async function squeeze(page: Page): Promise<void> {
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("squeeze", 1));
  await page.waitForTimeout(150);
  await page.evaluate(() => (window as any).mrposXr.controllers.right.updateButtonValue("squeeze", 0));
}

/** One gesture: the trigger (or pinch) pressed with the ray at ``from`` (target frame, the floor),
 * dragged to ``to`` in steps the frame loop follows, and released. */
export async function drag(
  page: Page,
  hand: Vec3,
  world: (x: number, z: number) => Vec3,
  from: [number, number],
  to: [number, number],
  input: Input = "controllers",
): Promise<void> {
  await aim(page, hand, world(...from), input);
  await page.waitForTimeout(250);
  await trigger(page, true, input);
  for (let k = 1; k <= 4; k++) {
    await aim(page, hand, world(from[0] + ((to[0] - from[0]) * k) / 4, from[1] + ((to[1] - from[1]) * k) / 4), input);
    await page.waitForTimeout(120);
  }
  await trigger(page, false, input);
}
