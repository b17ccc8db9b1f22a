// The keyboard: the menu's letters, Space held as Talk, the arrow keys moving the floor cursor,
// Enter placing by hand, U undo, C calibration; on the focused scene Tab picks what a spoken
// command acts on and Escape clears the pick.

import type { Picked } from "./inspector";
import type { Button } from "./menu";
import type { ClientState } from "./store";
import { ACTS_ON_BEACON } from "./commands";

const STEP_M = 0.1,
  FINE_STEP_M = 0.02; // Shift for fine steps
const ARROWS: Record<string, [number, number]> = {
  ArrowLeft: [-1, 0],
  ArrowRight: [1, 0],
  ArrowUp: [0, 1],
  ArrowDown: [0, -1],
};
const MENU_KEYS: Record<string, Button> = {
  b: "Beacon",
  Escape: "Back",
  o: "Off",
  a: "Add",
  e: "Edit",
  g: "Go",
  d: "Delete",
  p: "Place",
};

/** What Tab (step 1) or Shift-Tab (-1) picks next on the scene: places, beacons and robots, or in
 * Take, Go and Delete the beacons alone (what those modes act on); null: Tab leaves the scene. */
export function nextPick(s: ClientState, step: 1 | -1): Picked | null {
  const beacons = s.room.beacons.map((b) => ({ kind: "beacon" as const, id: b.id }));
  const all: Picked[] = ACTS_ON_BEACON.has(s.menu.mode)
    ? beacons
    : [
        ...s.room.labels.map((l) => ({ kind: "label" as const, id: l.id })),
        ...beacons,
        ...s.robots.map((r) => ({ kind: "robot" as const, id: r.robot_id })),
      ];
  const picked = s.picked;
  const at = picked ? all.findIndex((p) => p.kind === picked.kind && p.id === picked.id) : -1;
  const next = at === -1 ? (step > 0 ? 0 : all.length - 1) : at + step;
  return next < 0 || next >= all.length ? null : all[next];
}

export interface KeyActions {
  press(b: Button): void;
  talk(held: boolean): void;
  step(direction: [number, number], metres: number): void;
  /** Enter on the scene in Place mode. */
  handKey(): void;
  undo(): void;
  calibrate(): void;
  /** Tab on the scene: whether it picked something (else focus moves on out of the scene). */
  tab(step: 1 | -1): boolean;
  placingByHand(): boolean;
  clearPick(): void;
}

export function bindKeyboard(scene: HTMLElement, act: KeyActions): void {
  scene.addEventListener("keydown", (e) => {
    if (e.key === "Tab" && act.tab(e.shiftKey ? -1 : 1)) e.preventDefault();
  });
  addEventListener("keydown", (e) => {
    const target = e.target as HTMLElement;
    if (["INPUT", "TEXTAREA", "SELECT"].includes(target.tagName)) return;
    // a button reached with the keyboard is pressed by Space and Enter, as everywhere else
    const focusedControl =
      (target.tagName === "BUTTON" || target.tagName === "SUMMARY") &&
      target.id !== "talk" &&
      target.matches(":focus-visible");
    if (e.key === " ") {
      if (focusedControl) return;
      e.preventDefault();
      if (!e.repeat) act.talk(true);
      return;
    }
    if (e.key in ARROWS && !e.altKey && !e.ctrlKey && !e.metaKey) {
      e.preventDefault();
      act.step(ARROWS[e.key], e.shiftKey ? FINE_STEP_M : STEP_M);
      return;
    }
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === "Enter" && act.placingByHand() && target === scene) act.handKey();
    else if (e.key === "u") act.undo();
    else if (e.key === "c") act.calibrate();
    else if (e.key in MENU_KEYS) {
      if (e.key === "Escape") act.clearPick();
      act.press(MENU_KEYS[e.key]);
    }
  });
  addEventListener("keyup", (e) => {
    if (e.key === " ") act.talk(false);
  });
}
