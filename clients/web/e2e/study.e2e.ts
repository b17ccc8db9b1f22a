// The Stage button in real Chromium against a real mrpos demo: the experimenter (admin token)
// starts a trial on the page's headset token; the page shows it, counts a placement, and lets the
// participant end it because the experimenter allowed it.

import { afterEach, beforeEach, describe, expect, test } from "vitest";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { TLX_KEYS, TLX_PAIRS } from "../src/questionnaire";
import { placeTarget, targetToWorld } from "../src/frames";
import { aim, drag as rayDrag, layMarker, squeeze, trigger } from "./xr-input";
import {
  api,
  axeViolations,
  beaconAt,
  clearBeacons,
  closeAll,
  command,
  launch,
  open,
  OUT,
  pageWith,
  ready,
  speakPointing,
  spokenAdd,
  yawDeg,
} from "./harness";

const ADMIN = process.env.MRPOS_ADMIN_TOKEN ?? "";
const PAGE_TOKEN = "demo-headset"; // the name of mrpos demo's headset token, which the page signs in with
const asAdmin = <T = any>(method: string, path: string, body?: unknown) => api<T>(method, path, body, ADMIN);

/** Registered, with their consent to the study's text recorded (before a first trial). */
async function enrol(study: any, code: string): Promise<void> {
  await asAdmin("POST", `/v1/studies/${study.id}/participants`, { code });
  await asAdmin("POST", `/v1/studies/${study.id}/participants/${code}/consent`, { version: study.consent[0].version });
}

afterEach(closeAll);
beforeEach(clearBeacons);
afterEach(async () => {
  // a failed test leaves no trial running on the page's token
  for (const study of await asAdmin<any[]>("GET", "/v1/studies")) {
    for (const t of await asAdmin<any[]>("GET", `/v1/studies/${study.id}/trials`))
      if (t.running) await asAdmin("POST", `/v1/trials/${t.id}/end`);
  }
});

describe("the Stage button", () => {
  test("shows the running trial, its time and counts, and Done ends it when allowed", async () => {
    const page = await pageWith();
    await page.click("#stage");
    await expect.poll(() => page.textContent("#stage-status")).toBe("no trial running on this headset");
    expect(await page.isHidden("#stage-done")).toBe(true);

    const study = await asAdmin("POST", "/v1/studies", await asAdmin("GET", "/v1/studies/presets/paper"));
    const code = `P${Date.now() % 100000}`;
    await enrol(study, code);
    const trial = await asAdmin("POST", `/v1/studies/${study.id}/trials`, {
      participant: code,
      condition: "manual",
      stage: "Stage 1",
      token_name: PAGE_TOKEN,
      participant_ends: true,
    });
    await expect
      .poll(() => page.textContent("#stage-status"), { timeout: 10_000 })
      .toContain(`${code} · manual · Stage 1`);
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

  test("the manual condition: the menu offers Place only; a drag places a beacon, a drag from it moves it", async () => {
    const page = await pageWith();
    const study = await asAdmin("POST", "/v1/studies", await asAdmin("GET", "/v1/studies/presets/paper"));
    const code = `M${Date.now() % 100000}`;
    await enrol(study, code);
    const trial = await asAdmin("POST", `/v1/studies/${study.id}/trials`, {
      participant: code,
      condition: "manual",
      stage: "Stage 1",
      token_name: PAGE_TOKEN,
    });
    await page.click("#stage");
    await expect.poll(() => page.textContent("#stage-status"), { timeout: 10_000 }).toContain(`${code} · manual`);
    await page.keyboard.press("b");
    const offered = await page.$$eval("#menu button:not([hidden])", (bs) =>
      bs.map((b) => b.textContent!.split(" ")[0]),
    );
    expect(offered).toEqual(["Back", "Off", "Place"]);
    await page.keyboard.press("p");
    expect(await page.textContent("#mode")).toContain("Place: press where it stands");
    const target = study.stages[0].targets[0];
    const spot = { x: target.position.x, y: 0, z: target.position.z };
    // toward the tissue box, which the target faces at 210 degrees: 1 m along that heading
    const ahead = { x: spot.x + Math.sin((210 * Math.PI) / 180), y: 0, z: spot.z + Math.cos((210 * Math.PI) / 180) };
    await drag(page, spot, ahead);
    await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length).toBe(1);
    const [placed] = await api<any[]>("GET", "/v1/beacons");
    expect(Math.hypot(placed.position.x - spot.x, placed.position.z - spot.z)).toBeLessThan(0.05);
    expect(Math.abs(((yawDeg(placed.rotation) - 210 + 540) % 360) - 180)).toBeLessThan(3);
    // the beacon exists once the server committed it; the page writes its line when the answer arrives
    await expect.poll(() => page.textContent("#answer")).toContain("placed a beacon");
    expect(await page.isHidden("#talk")).toBe(true); // no speech in this condition
    await expect.poll(() => page.textContent("#stage-status")).toContain("1 add, 0 edit");
    await page.screenshot({ path: join(OUT, "manual-placed.png") });
    // a click on the beacon takes it; a press at the new spot, released there, then a click where it
    // should face: moved (an Edit)
    const moved = { x: spot.x + 0.3, y: 0, z: spot.z - 0.4 };
    await drag(page, spot, spot);
    await expect.poll(() => page.textContent("#answer")).toContain("took the beacon");
    await drag(page, moved, moved);
    await expect.poll(() => page.textContent("#answer")).toContain("now point where it faces");
    await drag(page, { x: moved.x + 1, y: 0, z: moved.z }, { x: moved.x + 1, y: 0, z: moved.z }); // faces +x
    await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons"))[0].version).toBe(2);
    const [after] = await api<any[]>("GET", "/v1/beacons");
    expect(Math.hypot(after.position.x - moved.x, after.position.z - moved.z)).toBeLessThan(0.05);
    expect(yawDeg(after.rotation)).toBeCloseTo(90, 0);
    // by keyboard: Enter places at the floor cursor, the arrows move the cursor, Enter faces it
    await page.focus("#scene");
    await page.keyboard.press("Enter");
    for (let k = 0; k < 5; k++) await page.keyboard.press("ArrowRight");
    await page.keyboard.press("Enter");
    await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length).toBe(2);
    const ended = await asAdmin("POST", `/v1/trials/${trial.id}/end`);
    expect([ended.metrics.adds, ended.metrics.edits]).toEqual([2, 1]);
    await expect
      .poll(() => page.textContent("#stage-status"), { timeout: 10_000 })
      .toBe("no trial running on this headset");
    await page.keyboard.press("Escape");
    const back = await page.$$eval("#menu button:not([hidden])", (bs) => bs.map((b) => b.textContent!.split(" ")[0]));
    expect(back).toEqual(["Back", "Off", "Add", "Edit", "Go", "Delete", "Place"]); // no trial: every mode
  });
});

describe("the experimenter's page", () => {
  test("the paper's procedure for one participant: consent, about you, voice calibration, instructions, practice, a spoken trial against the marks, its sheets on their device, a manual trial by IWER's controller, its sheets, the overall questionnaire, the report", async () => {
    const browser = await launch();
    try {
      const page = await open(browser, "study/", ADMIN, { width: 1440, height: 900 });
      await page.waitForSelector("body[data-ready=true]", { timeout: 20_000 });
      await page.click("#study-paper");
      await expect.poll(() => page.textContent("#answer")).toContain("Stage 1 (1 targets), Stage 2 (3 targets)");
      // the procedure itself, in a study of the paper's Stage 1 alone (one trial per condition), made
      // by the API from the same preset and picked on the page
      const paper = await asAdmin("GET", "/v1/studies/presets/paper");
      const one = await asAdmin("POST", "/v1/studies", {
        ...paper,
        name: `procedure ${Date.now() % 100000}`,
        stages: [paper.stages[0]],
      });
      await page.reload();
      await page.waitForSelector("body[data-ready=true]", { timeout: 20_000 });
      await page.selectOption("#study-pick", one.id);
      await expect.poll(() => page.textContent("#room-stage")).toContain("Stage 1: 1 target mark");
      const register = async (code: string) => {
        await page.fill("#participant-code", code);
        await page.keyboard.press("Enter"); // the form submits by keyboard
        await expect.poll(() => page.textContent("#people-table")).toContain(code);
        const studies = await asAdmin<any[]>("GET", "/v1/studies");
        return studies.flatMap((s) => s.participants).find((p: any) => p.code === code);
      };
      let code = `E${Date.now() % 100000}`;
      // orders come from the study's seeded allocation: the first two slots form a block holding
      // both orders, so of two participants one meets speech and pointing first
      const first = await register(code);
      if (first.order[0] !== "mrpos") {
        code = `${code}b`;
        expect((await register(code)).order[0]).toBe("mrpos");
        await page.selectOption("#participant-pick", code);
      }
      await page.fill("#trial-token", PAGE_TOKEN);
      // no trial before consent: the buttons wait for it
      expect(await page.isDisabled("#trial-start")).toBe(true);
      expect(await page.isDisabled("#practice-start")).toBe(true);
      await page.click("#consent-summary");
      expect(await page.textContent("#consent-text")).toContain("TEMPLATE");
      await page.click("#consent-record");
      await expect
        .poll(() => page.textContent("#consent-state"))
        .toContain(`${code}: consent version mrpos-template-1`);
      // the participant's own device (a real recording as its microphone): what the experimenter sends it
      const device = await pageWith(command("u02_enus").wav);
      await page.click("#send-demographics");
      await expect.poll(() => device.textContent("#prompt-title"), { timeout: 10_000 }).toBe("About you");
      await device.fill("#demo-age", "34");
      await device.check('input[name="ros"][value="1"]');
      await device.click("#prompt-submit"); // one item left: the sheet says which, and nothing is sent
      await expect
        .poll(() => device.textContent("#answer"))
        .toContain("your experience with VR, AR or MR: not answered yet");
      await device.check('input[name="xr"][value="2"]');
      await device.screenshot({ path: join(OUT, "participant-demographics.png") });
      expect(await axeViolations(device)).toEqual([]); // the sheet as a screen reader and a keyboard meet it
      await device.click("#prompt-submit");
      await expect.poll(() => device.textContent("#answer")).toContain("your answers are in");
      expect(await device.isHidden("#prompt-box")).toBe(true);
      await expect.poll(() => page.textContent("#device-state"), { timeout: 10_000 }).toContain("about you to");
      await expect.poll(() => page.textContent("#device-state"), { timeout: 10_000 }).toContain("done");
      // the paper's voice calibration: each place once, in its form, and what the recogniser heard
      await page.click("#send-calibration");
      await expect.poll(() => device.textContent("#prompt-title"), { timeout: 10_000 }).toBe("Voice calibration");
      expect(await device.textContent("#prompt-text")).toMatch(/^1 of \d+\. .*“Make an object here facing /);
      await expect.poll(() => device.textContent("#prompt-heard"), { timeout: 30_000 }).toMatch(/Heard: “.*facing/i); // as the recogniser hears it, misheard or not
      await device.screenshot({ path: join(OUT, "participant-calibration.png") });
      expect(await api<any[]>("GET", "/v1/beacons")).toHaveLength(0); // calibration makes nothing
      await device.click("#prompt-submit");
      await expect.poll(() => device.isHidden("#prompt-box")).toBe(true);
      // the next trial's instructions, from the study
      await page.click("#send-instructions");
      await expect
        .poll(() => device.textContent("#prompt-title"), { timeout: 10_000 })
        .toBe("Your next trial, Stage 1: Speech and pointing (MRPoS)");
      expect(await device.textContent("#prompt-text")).toContain("make one here facing the tissue box");
      await device.click("#prompt-submit");
      await expect.poll(() => device.isHidden("#prompt-box")).toBe(true);
      await device.context().browser()!.close(); // its microphone's recording is spoken: the trial gets its own
      const c = command("u01_enus");
      const headset = await pageWith(c.wav);
      // a beacon left from before: the practice round starts in a clean room
      await beaconAt(2.0, 1.0, "television");
      expect(await page.textContent("#practice-start")).toBe("Practice mrpos · Stage 1");
      await page.click("#practice-start");
      await expect.poll(() => page.textContent("#answer")).toContain("1 beacons cleared");
      await expect.poll(() => page.textContent("#trial-live")).toContain(`running (practice): ${code}`);
      await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length).toBe(0);
      await page.click("#trial-end");
      await expect.poll(() => page.textContent("#answer")).toContain("practice ended");
      expect(await page.textContent("#trial-start")).toBe(`Start mrpos · Stage 1 for ${code}`); // practice does not count
      await page.click("#trial-start");
      await expect.poll(() => page.textContent("#trial-live")).toContain(`running: ${code}`);
      // the participant speaks and points on their headset, the pointer following the recording's trace
      await headset.getByRole("button", { name: "Beacon" }).click();
      await headset.getByRole("button", { name: "Add" }).click();
      const said = await speakPointing(headset, c);
      expect(said.outcome).toBe("created");
      await expect.poll(() => page.textContent("#trial-live"), { timeout: 10_000 }).toContain("1 add");
      // the room from above: the stage's one mark, and the beacon scored against it
      await expect.poll(() => page.locator("#topview circle.beacon:not(.spare)").count(), { timeout: 10_000 }).toBe(1);
      expect(await page.locator("#topview circle.mark").count()).toBe(1);
      expect(await page.textContent("#topview title")).toContain("1 target mark, 1 beacons (1 on a mark, 0 spare)");
      await page.evaluate(() => scrollTo(0, 0)); // the whole session at a glance
      await page.screenshot({ path: join(OUT, "experimenter-running.png") });
      await page.click("#trial-end");
      await expect.poll(() => page.textContent("#answer")).toMatch(/ended: \d+\.\d s, 1 add, 0 edit, [\d.]+ cm/);
      await page.screenshot({ path: join(OUT, "experimenter.png") });
      await expect.poll(() => page.textContent("#trial-start")).toBe(`Start manual · Stage 1 for ${code}`); // their order's next
      for (const viewport of [
        { width: 1440, height: 900 },
        { width: 800, height: 900 },
      ]) {
        // axe-core: laptop, narrow
        await page.setViewportSize(viewport);
        expect(await axeViolations(page), `${viewport.width}x${viewport.height}`).toEqual([]);
      }
      await page.setViewportSize({ width: 1440, height: 900 });
      // the sheets after speech and pointing, on the participant's own device
      const sus = async (condition: string, shot?: string) => {
        // all 5 on positive items, 1 on negative ones: 100
        await page.click("#send-sus");
        await expect
          .poll(() => headset.textContent("#prompt-title"), { timeout: 10_000 })
          .toBe(`System Usability Scale — after: ${condition}`);
        for (let i = 0; i < 10; i++)
          await headset.check(`#prompt-box input[name="sus-${i}"][value="${i % 2 === 0 ? 5 : 1}"]`);
        if (shot) {
          await headset.screenshot({ path: join(OUT, shot) });
          expect(await axeViolations(headset)).toEqual([]);
        }
        await headset.click("#prompt-submit");
        await expect.poll(() => headset.textContent("#answer")).toContain("your answers are in");
      };
      // the weighted NASA-TLX (the study's): mental demand at 80, the rest at 50; each pair's first
      // subscale chosen (mental 5 times, physical 4, ... frustration never): (80*5 + 50*10)/15 = 60
      const tlx = async (condition: string, checkUnanswered = false) => {
        await page.click("#send-nasa-tlx");
        await expect
          .poll(() => headset.textContent("#prompt-title"), { timeout: 10_000 })
          .toBe(`NASA Task Load Index — after: ${condition}`);
        const slide = (i: number, v: number) =>
          headset.$eval(
            `#prompt-box input[name="tlx-${i}"]`,
            (el: any, v) => {
              el.value = String(v);
              el.dispatchEvent(new Event("input"));
            },
            v,
          );
        await slide(0, 80);
        if (checkUnanswered) {
          // a slider nobody moved is no answer (not 50): the sheet says which one, and nothing is sent
          await headset.click("#prompt-submit");
          await expect.poll(() => headset.textContent("#answer")).toContain("Physical demand: not answered yet");
        }
        for (let i = 1; i < 6; i++) await slide(i, 50);
        expect(await headset.isHidden("#tlx-weighted")).toBe(true); // the study says weighted: the pairs are asked
        // the pairs come in this participant's own order and sides; choose each pair's first subscale
        const sides = await headset.$$eval("#prompt-box fieldset", (sets) =>
          sets.map((s) => s.querySelector("input")!.value),
        );
        expect(new Set(sides).size).toBeGreaterThan(1);
        for (const [k, [a]] of TLX_PAIRS.entries())
          await headset.check(`#prompt-box input[name="pair-${k}"][value="${TLX_KEYS[a]}"]`);
        await headset.click("#prompt-submit");
        await expect.poll(() => headset.textContent("#answer")).toContain("your answers are in");
      };
      const SPOKEN = "Speech and pointing (MRPoS)",
        BY_HAND = "By hand (press, drag, release)";
      await sus(SPOKEN, "participant-sus.png");
      await tlx(SPOKEN, true);

      // the manual condition: its instructions, then MRNaB's gesture on the headset in WebXR, by IWER's controller
      await page.click("#send-instructions");
      await expect
        .poll(() => headset.textContent("#prompt-title"), { timeout: 10_000 })
        .toBe(`Your next trial, Stage 1: ${BY_HAND}`);
      await headset.click("#prompt-submit");
      await expect.poll(() => headset.isHidden("#prompt-box")).toBe(true);
      await page.click("#trial-start");
      await expect.poll(() => page.textContent("#trial-live")).toContain(`running: ${code} · manual · Stage 1`);
      const xrBrowser = await launch();
      try {
        const xr = await open(xrBrowser, "?emulate-xr");
        await ready(xr);
        await xr.click("#stage");
        await expect.poll(() => xr.textContent("#stage-status"), { timeout: 10_000 }).toContain(`${code} · manual`);
        const { hand, centre, arrowTip } = await layMarker(xr);
        const placement = placeTarget(centre, arrowTip);
        const world = (x: number, z: number) => targetToWorld(placement, { x, y: 0, z });
        await squeeze(xr); // grip: Place, the condition's one mode
        await expect.poll(() => xr.evaluate(() => (window as any).mrpos.mode)).toBe("hand");
        const mark = one.stages[0].targets[0].position,
          yaw = (210 * Math.PI) / 180; // the mark faces the tissue box at 210°
        await rayDrag(xr, hand, world, [mark.x, mark.z], [mark.x + Math.sin(yaw), mark.z + Math.cos(yaw)]); // on the mark
        await rayDrag(xr, hand, world, [1.0, 1.0], [1.0, 2.0]); // a second, elsewhere
        await expect.poll(async () => (await api<any[]>("GET", "/v1/beacons")).length, { timeout: 10_000 }).toBe(2);
        const spare = (await api<any[]>("GET", "/v1/beacons")).find(
          (b) => Math.hypot(b.position.x - 1.0, b.position.z - 1.0) < 0.1,
        )!;
        await aim(xr, hand, world(1.0, 1.0)); // select it (a press and release on it), then the same gesture moves it
        await xr.waitForTimeout(250);
        await trigger(xr, true);
        await trigger(xr, false);
        await rayDrag(xr, hand, world, [0.5, 0.5], [1.5, 0.5]);
        await expect
          .poll(async () => (await api<any>("GET", `/v1/beacons/${spare.id}`)).version, { timeout: 10_000 })
          .toBe(2);
        await expect.poll(() => page.textContent("#trial-live"), { timeout: 10_000 }).toContain("2 add, 1 edit");
        // a spoken command in the manual trial: refused, and counted as an attempt
        const spoken = await spokenAdd();
        expect(spoken.status).toBe(409);
        await expect.poll(() => page.textContent("#trial-live"), { timeout: 10_000 }).toContain("1 refused");
        await page.evaluate(() => scrollTo(0, 0)); // the whole session at a glance
        await page.screenshot({ path: join(OUT, "experimenter-manual.png") });
      } finally {
        await xrBrowser.close();
      }
      await page.click("#trial-end");
      await expect.poll(() => page.textContent("#answer")).toMatch(/ended: \d+\.\d s, 2 add, 1 edit, [\d.]+ cm/);
      const manual = (await asAdmin<any[]>("GET", `/v1/studies/${one.id}/trials`)).find(
        (t) => t.condition === "manual",
      )!;
      expect(manual.metrics.targets[0].location_error_m).toBeLessThan(0.05);
      expect(manual.metrics.targets[0].rotation_error_deg).toBeLessThan(3);
      expect(manual.metrics.refused).toBe(1);
      await sus(BY_HAND);
      await tlx(BY_HAND);
      const scored = (await asAdmin<any>("GET", `/v1/studies/${one.id}`)).sheets.filter(
        (x: any) => x.participant === code,
      );
      expect(scored.map((x: any) => [x.instrument, x.condition, x.score])).toEqual([
        ["demographics", "", 0],
        ["sus", "mrpos", 100],
        ["nasa-tlx", "mrpos", 60],
        ["sus", "manual", 100],
        ["nasa-tlx", "manual", 60],
      ]);
      // the overall questionnaire at the end, with a free answer (sealed in the log)
      await page.click("#send-overall");
      await expect.poll(() => headset.textContent("#prompt-title"), { timeout: 10_000 }).toBe("At the end");
      await headset.check('#prompt-box input[name="preferred"][value="0"]');
      await headset.fill("#overall-why", "speaking was quicker");
      await headset.click("#prompt-submit");
      await expect.poll(() => headset.textContent("#answer")).toContain("your answers are in");
      // the experimenter may enter a sheet too: the SUS, by keyboard and mouse: all 4 on positive items, 2 on negative ones -> 75
      for (let i = 0; i < 10; i++) await page.check(`input[name="sus-${i}"][value="${i % 2 === 0 ? 4 : 2}"]`);
      await page.locator("#sheet-form").scrollIntoViewIfNeeded();
      await page.screenshot({ path: join(OUT, "experimenter-sus.png") });
      await page.click("#sheet-form button[type=submit]");
      await expect.poll(() => page.textContent("#answer")).toMatch(new RegExp(`${code}'s SUS for manual: 75\\.0`));
      // the report, from the page alone
      const [download] = await Promise.all([page.waitForEvent("download"), page.click("#study-report")]);
      const zip = join(OUT, "report.zip");
      await download.saveAs(zip);
      const { execFileSync } = await import("node:child_process");
      const listing = execFileSync("python3", [
        "-c",
        "import sys, zipfile; z = zipfile.ZipFile(sys.argv[1]); print(' '.join(z.namelist())); print(z.read('trials.csv').decode())",
        zip,
      ]).toString();
      expect(listing).toContain("report.html");
      expect(listing).toContain(`${code},`); // its trial's row
      expect(listing).toContain("practice.csv");
      const people = execFileSync("python3", [
        "-c",
        "import sys, zipfile; print(zipfile.ZipFile(sys.argv[1]).read('participants.csv').decode())",
        zip,
      ]).toString();
      expect(people).toContain(`${code},34,1,2,mrpos,speaking was quicker`);
    } finally {
      await browser.close();
    }
  });
});

/** A mouse press at floor point ``from`` (target frame), moved to ``to`` and released there. */
async function drag(
  page: Page,
  from: { x: number; y: number; z: number },
  to: { x: number; y: number; z: number },
): Promise<void> {
  const a = await page.evaluate((p) => (window as any).mrpos.project(p), from);
  const b = await page.evaluate((p) => (window as any).mrpos.project(p), to);
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  for (let k = 1; k <= 5; k++) await page.mouse.move(a.x + ((b.x - a.x) * k) / 5, a.y + ((b.y - a.y) * k) / 5);
  await page.mouse.up();
}
