// The Stage button in real Chromium against a real mrpos demo: the experimenter (admin token)
// starts a trial on the page's headset token; the page shows it, counts a placement, and lets the
// participant end it because the experimenter allowed it.

import { afterEach, beforeEach, describe, expect, test } from "vitest";
import { join } from "node:path";
import { OUT, api, beaconAt, clearBeacons, closeAll, pageWith } from "./harness";

const ADMIN = process.env.MRPOS_ADMIN_TOKEN ?? "";
const PAGE_TOKEN = "demo-headset"; // the name of mrpos demo's headset token, which the page signs in with
const asAdmin = <T = any>(method: string, path: string, body?: unknown) => api<T>(method, path, body, ADMIN);

afterEach(closeAll);
beforeEach(clearBeacons);

describe("the Stage button", () => {
  test("shows the running trial, its time and counts, and Done ends it when allowed", async () => {
    const page = await pageWith();
    await page.click("#stage");
    await expect.poll(() => page.textContent("#stage-status")).toBe("no trial running on this headset");
    expect(await page.isHidden("#stage-done")).toBe(true);

    const study = await asAdmin("POST", "/v1/studies", await asAdmin("GET", "/v1/studies/presets/paper"));
    const code = `P${Date.now() % 100000}`;
    await asAdmin("POST", `/v1/studies/${study.id}/participants`, { code });
    const trial = await asAdmin("POST", `/v1/studies/${study.id}/trials`, { participant: code, condition: "manual", stage: "Stage 1", token_name: PAGE_TOKEN, participant_ends: true });
    await expect.poll(() => page.textContent("#stage-status"), { timeout: 10_000 }).toContain(`${code} · manual · Stage 1`);
    expect(await page.getAttribute("#stage", "class")).toContain("running");
    await beaconAt(-0.6, 3.5, "tissue box"); // a placement by the participant's token
    await expect.poll(() => page.textContent("#stage-status"), { timeout: 10_000 }).toContain("1 add, 0 edit");
    await page.screenshot({ path: join(OUT, "stage.png") });
    await page.click("#stage-done");
    await expect.poll(() => page.textContent("#answer")).toMatch(/Stage 1 done in \d+\.\d s/);
    await expect.poll(() => page.textContent("#stage-status")).toBe("no trial running on this headset");
    const ended = await asAdmin("GET", `/v1/trials/${trial.id}`);
    expect(ended.running).toBe(false);
    expect(ended.metrics.adds).toBe(1);
    expect(ended.metrics.targets[0].location_error_m).toBeLessThan(0.1);
  });
});
