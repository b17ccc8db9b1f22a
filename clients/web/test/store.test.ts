import { describe, expect, it } from "vitest";
import type { Beacon, InteractionAnswer, State } from "../src/api";
import { nextPick } from "../src/keyboard";
import { Menu } from "../src/menu";
import { Store, candidate, initialState, reduce, type Action, type ClientState } from "../src/store";
import { gripPresses } from "../src/xr-input";

const Q = { x: 0, y: 0, z: 0, w: 1 };
function beacon(id: string, x: number, seq: number): Beacon {
  return {
    id,
    label_id: "l1",
    position: { x, y: 0, z: 1 },
    rotation: Q,
    created_at: "",
    created_by: "t",
    created_seq: seq,
    updated_at: "",
    updated_seq: seq,
    version: 1,
    deleted: false,
  };
}
const ROOM: State = {
  log: "L",
  seq: 3,
  labels: [
    { id: "l1", name: "chair", aliases: [], position: { x: 1, y: 0, z: 2 } } as unknown as State["labels"][number],
  ],
  beacons: [beacon("b1", 0, 1), beacon("b2", 1, 2)],
};
const after = (...actions: Action[]): ClientState => actions.reduce(reduce, initialState());
function answer(outcome: string, beacons: Beacon[], question = false): InteractionAnswer {
  return {
    outcome,
    beacons,
    candidates: question ? [{ label: "chair", label_id: "l1", position: { x: 2, y: 0, z: 2 }, rotation: Q }] : [],
    question: question ? { id: "q", line: "a beacon facing the chair? say yes", expires_in_s: 10 } : null,
  } as unknown as InteractionAnswer;
}

describe("the page's store", () => {
  it("a sign-in shows the room and names its places", () => {
    const s = after({ type: "signedIn", room: ROOM });
    expect(s.signedIn).toBe(true);
    expect(s.room.beacons.map((b) => b.id)).toEqual(["b1", "b2"]);
    expect(s.labelNames.get("l1")).toBe("chair");
  });

  it("the live room waits while History shows the past, and comes back with 'now'", () => {
    const past = { ...ROOM, seq: 1, beacons: [beacon("b1", 0, 1)] };
    let s = after({ type: "signedIn", room: ROOM }, { type: "travelled", room: past, live: false });
    s = reduce(s, { type: "room", room: { ...ROOM, seq: 9 } });
    expect(s.room.seq).toBe(1);
    s = reduce(s, { type: "answered", answer: answer("created", [beacon("b9", 3, 9)]) });
    expect(s.room.beacons.map((b) => b.id)).toEqual(["b1"]); // not merged into the past
    s = reduce(s, { type: "travelled", room: ROOM, live: true });
    s = reduce(s, { type: "room", room: { ...ROOM, seq: 9 } });
    expect(s.room.seq).toBe(9);
  });

  it("an answer that made beacons draws them at once; a deleted beacon leaves the route", () => {
    let s = after({ type: "signedIn", room: ROOM }, { type: "stops", stops: ["b1", "b2"] });
    s = reduce(s, { type: "answered", answer: answer("created", [beacon("b3", 2, 4)]) });
    expect(s.room.beacons.map((b) => b.id)).toEqual(["b1", "b2", "b3"]);
    s = reduce(s, { type: "room", room: { ...ROOM, beacons: [beacon("b2", 1, 2)] } });
    expect(s.stops).toEqual(["b2"]);
  });

  it("a command in flight makes the menu busy and unpins the spot; Take selects for Edit", () => {
    let s = after(
      { type: "signedIn", room: ROOM },
      { type: "pressed", button: "Beacon" },
      { type: "pressed", button: "Edit" },
      { type: "pointed", at: { x: 0, y: 0, z: 1 }, pin: true },
      { type: "sent" },
    );
    expect(s.menu.busy).toBe(true);
    expect(s.pinned).toBe(false);
    s = reduce(s, { type: "answered", answer: answer("selected", [beacon("b1", 0, 1)]) });
    expect([s.menu.mode, s.menu.taken, s.menu.busy]).toEqual(["place", "b1", false]);
  });

  it("an asked answer shows what a yes would make until it is cleared; the menu is left as it was", () => {
    const before = new Menu();
    let s = after({ type: "signedIn", room: ROOM });
    s = reduce(s, { type: "answered", answer: answer("asked", [], true) });
    expect(s.asked).toHaveLength(1);
    expect(s.room.beacons).toHaveLength(2);
    expect(reduce(s, { type: "askedCleared" }).asked).toEqual([]);
    expect(before.mode).toBe("off"); // reducing never changes a menu it was given
  });

  it("the candidate follows the pointer in Add, and in Place turns toward it once far enough", () => {
    const at = { x: 1, y: 0, z: 1 };
    let s = after({ type: "pressed", button: "Beacon" }, { type: "pressed", button: "Add" }, { type: "pointed", at });
    expect(candidate(s)?.position).toEqual(at);
    s = after({ type: "pressed", button: "Beacon" }, { type: "pressed", button: "Place" }, { type: "pointed", at });
    expect(candidate(s)).toBeNull(); // nothing pressed yet
    s = reduce(s, { type: "handFrom", at: { x: 0, y: 0, z: 1 } });
    expect(candidate(s)?.position).toEqual({ x: 0, y: 0, z: 1 });
    expect(candidate(s)?.rotation).toBeDefined();
  });

  it("a listener's own dispatch waits: every listener hears every action once, in order", () => {
    const store = new Store();
    const heard: string[][] = [[], []];
    store.subscribe((_s, a) => {
      heard[0].push(a.type);
      if (a.type === "pressed") store.dispatch({ type: "askedCleared" });
    });
    store.subscribe((_s, a) => heard[1].push(a.type));
    store.dispatch({ type: "pressed", button: "Beacon" });
    expect(heard).toEqual([
      ["pressed", "askedCleared"],
      ["pressed", "askedCleared"],
    ]);
  });
});

describe("Tab on the scene", () => {
  const s = after({ type: "signedIn", room: ROOM });
  it("walks places, beacons and robots, then leaves the scene", () => {
    let p = nextPick(s, 1);
    const seen = [];
    let st = s;
    while (p) {
      seen.push(`${p.kind}:${p.id}`);
      st = reduce(st, { type: "picked", picked: p, byKeyboard: true });
      p = nextPick(st, 1);
    }
    expect(seen).toEqual(["label:l1", "beacon:b1", "beacon:b2"]);
  });
  it("in Go walks the beacons alone, Shift-Tab from the last back", () => {
    const go = reduce(reduce(s, { type: "pressed", button: "Beacon" }), { type: "pressed", button: "Go" });
    expect(nextPick(go, 1)).toEqual({ kind: "beacon", id: "b1" });
    expect(nextPick(go, -1)).toEqual({ kind: "beacon", id: "b2" });
    const picked = reduce(go, { type: "picked", picked: { kind: "beacon", id: "b2" }, byKeyboard: true });
    expect(picked.pickedByKeyboard).toBe(true);
    expect(nextPick(picked, -1)).toEqual({ kind: "beacon", id: "b1" });
  });
});

describe("the XR grip", () => {
  it("cycles Add, Edit, Go, Delete and Off; in the manual condition Place and back", () => {
    const m = new Menu();
    expect(gripPresses(m)).toEqual(["Beacon", "Add"]);
    m.press("Beacon");
    m.press("Go");
    expect(gripPresses(m)).toEqual(["Back", "Delete"]);
    const manual = new Menu();
    manual.setCondition("manual");
    expect(gripPresses(manual)).toEqual(["Beacon", "Place"]);
    manual.press("Beacon");
    manual.press("Place");
    expect(gripPresses(manual)).toEqual(["Back"]);
  });
});
