import { describe, expect, it } from "vitest";
import { yawDeg } from "../src/frames";
import { HandPlacement } from "../src/hand";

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
