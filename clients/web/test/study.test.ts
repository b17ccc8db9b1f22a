import { describe, expect, it } from "vitest";
import type { Beacon, Label, Participant, Study, Trial } from "../src/api";
import { consentLine, nextUp } from "../src/experimenter";
import { arrowTip, describe as say, topView } from "../src/marks";

const yawQuat = (deg: number) => ({
  x: 0,
  y: Math.sin((deg * Math.PI) / 360),
  z: 0,
  w: Math.cos((deg * Math.PI) / 360),
});
const stage = {
  name: "Stage 2",
  targets: [
    { position: { x: 1.5, y: 0, z: 2 }, yaw_deg: 0, label_id: null },
    { position: { x: -1, y: 0, z: 0.5 }, yaw_deg: 90, label_id: null },
  ],
};
const beacon = (id: string, x: number, z: number, yaw = 0) =>
  ({ id, position: { x, y: 0, z }, rotation: yawQuat(yaw) }) as unknown as Beacon;
const trial = (over: Partial<Trial>) =>
  ({ participant: "P01", condition: "mrpos", stage: "Stage 1", running: false, practice: false, ...over }) as Trial;

describe("the room from above", () => {
  it("pairs each beacon with the mark the trial scores it against; the rest are spare", () => {
    const scored = {
      metrics: {
        targets: [
          { target: 0, beacon_id: "b1" },
          { target: 1, beacon_id: null },
        ],
      },
    } as unknown as Trial;
    const view = topView(
      stage,
      [beacon("b1", 1.45, 2.1, 5), beacon("b2", 3, 3)],
      [{ name: "chair", position: { x: 1.5, y: 0, z: 3 } } as Label],
      scored,
    );
    expect(view.beacons.map((b) => [b.id, b.target])).toEqual([
      ["b1", 0],
      ["b2", null],
    ]);
    expect(view.beacons[0].yawDeg).toBeCloseTo(5, 9);
    expect(say(view)).toBe("The room from above: 2 target marks, 2 beacons (1 on a mark, 1 spare), 1 places");
  });

  it("leaves room for the rightmost place's name", () => {
    const view = topView(stage, [], [{ name: "coffee machine", position: { x: 3, y: 0, z: 0 } } as Label], null);
    expect(view.viewBox[0] + view.viewBox[2]).toBeCloseTo(4.2, 9);
  });

  it("frames every mark, beacon, place and the origin with a margin, forward (+z) up", () => {
    const view = topView(stage, [beacon("b", 3, -2)], [], null);
    const [x, y, w, h] = view.viewBox;
    expect([x, x + w]).toEqual([-1.6, 3.6]); // x from -1 to 3, 0.6 m each side
    expect([y, y + h]).toEqual([-2.6, 2.6]); // drawing y = -z: z from -2 to 2
    expect(view.beacons[0].target).toBeNull(); // no trial: nothing scored
  });

  it("draws a heading as Unity yaw says: 0 faces +z (up), 90 faces +x (right)", () => {
    const [ux, uy] = arrowTip(0, 0, 0, 1),
      [rx, ry] = arrowTip(0, 0, 90, 1);
    expect(ux).toBeCloseTo(0, 12);
    expect(uy).toBeCloseTo(-1, 12);
    expect(rx).toBeCloseTo(1, 12);
    expect(ry).toBeCloseTo(0, 12);
  });
});

describe("the experimenter's steps", () => {
  const study = {
    participants: [{ code: "P01", order: ["mrpos", "manual"] }],
    stages: [{ name: "Stage 1" }, { name: "Stage 2" }],
  } as unknown as Study;

  it("a practice round leaves the same trial next; a scored one moves on, in the participant's order", () => {
    expect(nextUp(study, "P01", [])).toEqual({ condition: "mrpos", stage: "Stage 1" });
    expect(nextUp(study, "P01", [trial({ practice: true })])).toEqual({ condition: "mrpos", stage: "Stage 1" });
    expect(nextUp(study, "P01", [trial({ running: true })])).toEqual({ condition: "mrpos", stage: "Stage 1" });
    const done = [trial({}), trial({ stage: "Stage 2" })];
    expect(nextUp(study, "P01", done)).toEqual({ condition: "manual", stage: "Stage 1" });
    expect(
      nextUp(study, "P01", [...done, trial({ condition: "manual" }), trial({ condition: "manual", stage: "Stage 2" })]),
    ).toBeNull();
  });

  it("a consent reads as its version and minute, in UTC", () => {
    expect(consentLine({ code: "P01", order: [], consent: null } as unknown as Participant)).toBe("not yet");
    const agreed = {
      code: "P01",
      order: [],
      consent: { participant: "P01", version: "v2", at: "2026-12-24T05:31:07.123456Z" },
    } as unknown as Participant;
    expect(consentLine(agreed)).toBe("version v2, 2026-12-24 05:31 UTC");
  });
});
