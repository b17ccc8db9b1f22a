import { describe, expect, it } from "vitest";
import type { Robot, State } from "../src/api";
import { inspect } from "../src/inspector";

const beacon = {
  id: "b1",
  label_id: null,
  position: { x: 1, y: 0, z: 2 },
  rotation: { x: 0, y: 0, z: 0, w: 1 },
  version: 1,
  created_by: "hl2",
};
const state = { beacons: [beacon], labels: [] } as unknown as State;

describe("the inspector", () => {
  it("says which robot's map rules a beacon out, and why", () => {
    const robots = [
      { robot_id: "r1", unreachable: [{ beacon_id: "b1", why: "(2.00, -1.00) in robot r1's map is in an obstacle" }] },
      { robot_id: "r2", unreachable: [] },
    ] as unknown as Robot[];
    const rows = inspect({ kind: "beacon", id: "b1" }, state, robots, null)!.rows;
    expect(rows).toContainEqual(["r1 cannot go", "(2.00, -1.00) in robot r1's map is in an obstacle"]);
    expect(rows.some(([k]) => k.startsWith("r2"))).toBe(false);
  });
});
