import { describe, expect, it } from "vitest";
import type { Schemas } from "../src/api";
import { conditionText } from "../src/robotstatus";

const pose = { position: { x: 0, y: 0, z: 0 }, rotation: { x: 0, y: 0, z: 0, w: 1 } };
const robot = (over: Partial<Schemas["Robot"]>): Schemas["Robot"] =>
  ({
    robot_id: "r1",
    pose,
    age_s: 0.1,
    stale: false,
    navigation: null,
    condition: null,
    unreachable: [],
    map: null,
    path: null,
    ...over,
  }) as Schemas["Robot"];
const condition = (over: Partial<NonNullable<Schemas["Robot"]["condition"]>>) => ({
  localised: true,
  navigation_ready: true,
  battery_pct: null,
  charging: null,
  docked: null,
  age_s: 0.5,
  ...over,
});

describe("a robot's condition in words", () => {
  it("says nothing of a localised robot that reports nothing else", () => {
    expect(conditionText(robot({}))).toBe("");
    expect(conditionText(robot({ condition: condition({}) }))).toBe("");
  });
  it("says a robot with no pose is not localised, and what to do", () => {
    expect(conditionText(robot({ pose: null, age_s: null, stale: true }))).toBe(
      "not localised: give it its initial pose",
    );
    expect(conditionText(robot({ condition: condition({ localised: false }) }))).toContain("not localised");
    // localised by its own account, its pose not reported yet (its daemon's reports back off while a backend restarts)
    expect(conditionText(robot({ pose: null, age_s: null, stale: true, condition: condition({}) }))).toBe(
      "no pose report yet",
    );
  });
  it("names Nav2 inactive, the battery, charging and docked", () => {
    const text = conditionText(
      robot({ condition: condition({ navigation_ready: false, battery_pct: 41.6, charging: true, docked: true }) }),
    );
    expect(text).toBe("Nav2 not active · battery 42 %, charging · docked");
  });
});
