import { describe, expect, it } from "vitest";
import { PointerTrace } from "../src/sampler";
import { Menu } from "../src/menu";
import { SseParser } from "../src/sse";

describe("pointer sampler", () => {
  it("one sample per 0.1 s slot from voice onset, times increasing, off-floor slots skipped", () => {
    const t = new PointerTrace(10);
    const at = (x: number) => ({ x, y: 0, z: 1 });
    for (const [now, p] of [
      [10, at(0)],
      [10.04, at(9)],
      [10.1, at(1)],
      [10.2, null],
      [10.31, at(3)],
      [10.55, at(5)],
    ] as const)
      t.tick(now, p);
    expect(t.samples.map((s) => [s.t, s.x])).toEqual([
      [0, 0],
      [0.1, 1],
      [0.3, 3],
      [0.5, 5],
    ]);
  });
});

describe("hand menu", () => {
  it("Beacon opens the modes; Back and Off leave them", () => {
    const m = new Menu();
    expect(m.buttons).toEqual(["Beacon"]);
    m.press("Beacon");
    expect(m.buttons).toEqual(["Back", "Off", "Add", "Edit", "Go", "Delete", "Place"]);
    m.press("Add");
    expect(m.request()).toEqual({ mode: "add" });
    m.press("Back");
    expect(m.mode).toBe("menu");
    m.press("Go");
    m.press("Off");
    expect(m.mode).toBe("off");
    expect(m.listening).toBe(false);
  });

  it("in a trial the menu offers only what its condition allows, and a manual one never listens", () => {
    const m = new Menu();
    m.press("Beacon");
    m.press("Add");
    m.setCondition("manual");
    expect(m.mode).toBe("menu"); // a spoken mode is left
    expect(m.buttons).toEqual(["Back", "Off", "Place"]);
    m.press("Place");
    expect(m.mode).toBe("hand");
    expect(m.listening).toBe(false);
    expect(m.request()).toBeNull();
    m.setCondition("mrpos");
    expect(m.mode).toBe("menu");
    expect(m.buttons).toEqual(["Back", "Off", "Add", "Edit", "Go", "Delete"]);
    m.setCondition(null);
    expect(m.buttons).toContain("Place");
  });

  it("Edit takes a beacon, then places it, and is busy while a command is in flight", () => {
    const m = new Menu();
    m.press("Beacon");
    m.press("Edit");
    expect(m.request()).toEqual({ mode: "take" });
    m.sent();
    expect(m.listening).toBe(false);
    m.press("Off"); // ignored while busy
    expect(m.mode).toBe("take");
    m.answered({ outcome: "selected", beacons: [{ id: "b1" }] });
    expect(m.mode).toBe("place");
    expect(m.request()).toEqual({ mode: "edit", beacon_id: "b1" });
    m.sent();
    m.answered({ outcome: "ignored", beacons: [] });
    expect(m.mode).toBe("place"); // say it again
    m.sent();
    m.answered({ outcome: "moved", beacons: [{ id: "b1" }] });
    expect(m.mode).toBe("take");
    m.sent();
    m.answered(null); // a failed request frees the menu
    expect(m.busy).toBe(false);
  });
});

describe("SSE parser", () => {
  it("parses events split anywhere, skips comments, keeps the last id", () => {
    const p = new SseParser();
    const text =
      ': ping\n\nid: 7\nevent: BeaconCreated\ndata: {"seq": 7}\n\nid: 8\r\nevent: BeaconMoved\r\ndata: {"a":\r\ndata: 1}\r\n\r\n';
    const out = [];
    for (let i = 0; i < text.length; i += 5) out.push(...p.push(text.slice(i, i + 5)));
    expect(out).toEqual([
      { id: "7", event: "BeaconCreated", data: '{"seq": 7}' },
      { id: "8", event: "BeaconMoved", data: '{"a":\n1}' },
    ]);
  });
});
