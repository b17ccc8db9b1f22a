import { describe, expect, it } from "vitest";
import type { Navigation, State } from "../src/api";
import { DONE, describeNavigation } from "../src/navigations";

const state = { beacons: [{ id: "b1", label_id: "l1" }] } as unknown as State;
const labels = new Map([["l1", "printer"]]);

function nav(status: string, extra: Partial<Navigation> = {}): Navigation {
  return {
    id: "n1",
    beacon_id: "b1",
    robot_id: "robot-1",
    waypoints: [],
    status,
    feedback: null,
    error_code: null,
    error_msg: null,
    ...extra,
  } as unknown as Navigation;
}

describe("a navigation as a person reads it", () => {
  it("says how far is left and when Nav2 had to recover", () => {
    const line = describeNavigation(
      nav("active", { feedback: { distance_remaining_m: 2.04, recoveries: 2 } }),
      state,
      labels,
    );
    expect(line).toBe("robot-1 → beacon facing printer: active, 2.0 m to go, 2 recoveries");
  });

  it("says why a navigation failed, and a replaced one is over", () => {
    const failed = nav("failed", { error_code: 208, error_msg: "no path to the goal (Nav2 error 208)" });
    expect(describeNavigation(failed, state, labels)).toBe(
      "robot-1 → beacon facing printer: failed (no path to the goal (Nav2 error 208))",
    );
    expect(describeNavigation(nav("replaced"), state, labels)).toBe("robot-1 → beacon facing printer: replaced");
    expect(DONE.has("replaced")).toBe(true);
  });

  it("says how the server chose the robot where the Go named none", () => {
    const chosen = nav("accepted", { chosen: "nearest free robot, 5.2 m by path on its map" });
    expect(describeNavigation(chosen, state, labels)).toBe(
      "robot-1 → beacon facing printer: accepted — nearest free robot, 5.2 m by path on its map",
    );
  });
});
