import { describe, expect, it } from "vitest";
import { yawDeg } from "../src/frames";
import { HandPlacement, SELECT_M, beaconNear, preview } from "../src/hand";

describe("placing by hand", () => {
  it("a drag sets the spot at the press and the heading toward the release", () => {
    const h = new HandPlacement();
    h.press({ x: 1, y: 0.3, z: 2 });
    const p = h.aim({ x: 2, y: 0, z: 2 })!;
    expect(p.position).toEqual({ x: 1, y: 0, z: 2 }); // on the floor
    expect(yawDeg(p.rotation)).toBeCloseTo(90); // toward +x
    expect(p.beaconId).toBeNull();
    expect(h.pending).toBeNull();
  });

  it("a release where it was pressed waits for the heading; a taken beacon is moved", () => {
    const h = new HandPlacement();
    h.take("b1");
    expect(h.taken).toBe("b1");
    h.press({ x: 0, y: 0, z: 0 });
    expect(h.aim({ x: 0.05, y: 0, z: 0.05 })).toBeNull();
    expect(h.pending).toEqual({ x: 0, y: 0, z: 0 });
    const p = h.aim({ x: 0, y: 0, z: -1 })!;
    expect(Math.abs(yawDeg(p.rotation))).toBeCloseTo(180);
    expect(p.beaconId).toBe("b1");
    expect(h.taken).toBeNull();
  });

  it("times the gesture from the press to the release that set the heading", () => {
    let now = 1000;
    const h = new HandPlacement(() => now);
    h.press({ x: 0, y: 0, z: 0 });
    now += 400;
    expect(h.aim({ x: 0.05, y: 0, z: 0 })).toBeNull(); // too short a drag: still waiting
    now += 850;
    expect(h.aim({ x: 1, y: 0, z: 0 })!.seconds).toBe(1.25);
  });
});

describe("the gesture in AR (a ray on the floor)", () => {
  const beacons = [
    { id: "a", position: { x: 0, y: 0, z: 0 } },
    { id: "b", position: { x: 0.2, y: 0, z: 0 } },
  ];

  it("a press selects the nearest beacon within a hand's width, and none farther", () => {
    expect(beaconNear(beacons, { x: 0.15, y: 0, z: 0.05 })?.id).toBe("b");
    expect(beaconNear(beacons, { x: -0.1, y: 0, z: 0 })?.id).toBe("a");
    expect(beaconNear(beacons, { x: 0.2 + SELECT_M + 0.01, y: 0, z: 0 })).toBeNull();
  });

  it("the beacon being placed turns with the drag once it is long enough to be a heading", () => {
    expect(preview(null, { x: 1, y: 0, z: 0 })).toBeNull();
    expect(preview({ x: 0, y: 0, z: 0 }, { x: 0.1, y: 0, z: 0 })).toBeNull();
    const turned = preview({ x: 0, y: 0, z: 0 }, { x: 0, y: 0, z: -1 })!;
    expect(Math.abs(yawDeg(turned.rotation))).toBeCloseTo(180); // toward -z
  });
});
