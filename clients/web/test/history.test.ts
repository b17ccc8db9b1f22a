import { describe, expect, it } from "vitest";
import type { ApiEvent } from "../src/api";
import { describeEvent } from "../src/history";

function event(type: string, stream_type: string, payload: unknown): ApiEvent {
  return {
    seq: 7,
    stream_id: "s1",
    stream_type,
    version: 1,
    type,
    schema_version: 1,
    payload,
    metadata: {
      actor: { name: "hololens-1", role: "headset" },
      recorded_at: "2026-12-18T10:00:05.000Z",
      correlation_id: null,
      idempotency_key: null,
      undoes: null,
    },
  } as unknown as ApiEvent;
}

describe("history lines", () => {
  it("say who said what in a trial, and what came of it", () => {
    const line = describeEvent(
      event("CommandHeard", "trial", {
        mode: "add",
        outcome: "ignored",
        transcript: "the chair is broken",
        reason: "not a request",
        beacon_ids: [],
      }),
      new Map(),
    );
    expect(line).toBe("10:00:05 hololens-1 (headset): CommandHeard add: ignored “the chair is broken”");
    const started = describeEvent(
      event("TrialStarted", "trial", {
        study_id: "x",
        participant: "P01",
        condition: "manual",
        stage: "Stage 2",
        token_name: "hololens-1",
      }),
      new Map(),
    );
    expect(started).toContain("TrialStarted P01 manual Stage 2");
  });

  it("name the place a beacon faces", () => {
    const line = describeEvent(
      event("BeaconCreated", "beacon", {
        position: { x: 0, y: 0, z: 0 },
        rotation: { x: 0, y: 0, z: 0, w: 1 },
        label_id: "l1",
      }),
      new Map([["l1", "chair"]]),
    );
    expect(line).toBe("10:00:05 hololens-1 (headset): BeaconCreated → chair");
  });
});

describe("the Stage line", () => {
  it("names the participant, condition, stage, time and counts, or that none runs", async () => {
    const { describeTrial } = await import("../src/stage");
    expect(describeTrial(null, 0)).toBe("no trial running on this headset");
    const t = { participant: "P03", condition: "manual", stage: "Stage 2", metrics: { adds: 2, edits: 1 } } as any;
    expect(describeTrial(t, 12.4)).toBe("P03 · manual · Stage 2 · 12 s · 2 add, 1 edit");
  });
});

describe("the experimenter's next trial", () => {
  it("walks a participant's conditions in their order, each stage in the study's order", async () => {
    const { nextUp } = await import("../src/experimenter");
    const study = {
      participants: [{ code: "P01", order: ["manual", "mrpos"] }],
      stages: [{ name: "Stage 1" }, { name: "Stage 2" }],
    } as any;
    const trial = (condition: string, stage: string, running = false) =>
      ({ participant: "P01", condition, stage, running }) as any;
    expect(nextUp(study, "P01", [])).toEqual({ condition: "manual", stage: "Stage 1" });
    expect(nextUp(study, "P01", [trial("manual", "Stage 1", true)])).toEqual({ condition: "manual", stage: "Stage 1" }); // not ended yet
    expect(nextUp(study, "P01", [trial("manual", "Stage 1"), trial("manual", "Stage 2")])).toEqual({
      condition: "mrpos",
      stage: "Stage 1",
    });
    const all = ["manual", "mrpos"].flatMap((c) => ["Stage 1", "Stage 2"].map((s) => trial(c, s)));
    expect(nextUp(study, "P01", all)).toBeNull();
  });
});

describe("the NASA-TLX sheet", () => {
  it("asks the 15 pairs in the server's order (each subscale with every later one)", async () => {
    const { TLX_PAIRS, TLX_KEYS } = await import("../src/questionnaire");
    expect(TLX_PAIRS).toHaveLength(15);
    expect(TLX_PAIRS.slice(0, 6)).toEqual([
      [0, 1],
      [0, 2],
      [0, 3],
      [0, 4],
      [0, 5],
      [1, 2],
    ]);
    expect(TLX_PAIRS.at(-1)).toEqual([4, 5]);
    expect(TLX_KEYS).toEqual(["mental", "physical", "temporal", "performance", "effort", "frustration"]);
  });

  it("shows each participant the pairs in an order and on sides of their own, the same every time", async () => {
    const { pairLayout } = await import("../src/questionnaire");
    const p01 = pairLayout("P01");
    expect([...p01.order].sort((a, b) => a - b)).toEqual([...Array(15).keys()]); // every pair once
    expect(pairLayout("P01")).toEqual(p01);
    const p02 = pairLayout("P02");
    expect(p02.order).not.toEqual(p01.order);
    expect(p01.swapped.some(Boolean) && !p01.swapped.every(Boolean)).toBe(true);
    // over many participants each pair is shown first about as often as any other
    const firsts = new Array(15).fill(0);
    for (let k = 0; k < 1500; k++) firsts[pairLayout(`P${k}`).order[0]]++;
    expect(Math.min(...firsts)).toBeGreaterThan(50);
  });
});
