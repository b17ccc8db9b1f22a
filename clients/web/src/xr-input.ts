// WebXR's input in the page: the controller's ray is the pointer; the trigger is Talk, or in the
// manual condition MRNaB's gesture (press on the floor, drag to turn, release to confirm); the
// grip cycles the modes the hand menu offers.

import type { PanelContext } from "./context";
import type { Button, Menu } from "./menu";
import type { Pointing } from "./pointing";
import type { SceneView } from "./scene";
import { XrController } from "./xr";

const CYCLE: Button[] = ["Add", "Edit", "Go", "Delete", "Off"];
const BUTTON_OF: Partial<Record<Menu["mode"], Button>> = {
  add: "Add",
  take: "Edit",
  place: "Edit",
  go: "Go",
  delete: "Delete",
};

/** The presses the grip makes: to the menu, then the mode after this one (the gesture baseline
 * has one mode: Place, or off). */
export function gripPresses(menu: Menu): Button[] {
  if (menu.condition === "manual") {
    const opened: Button[] = menu.mode === "off" ? ["Beacon"] : [];
    return [...opened, menu.mode === "hand" ? "Back" : "Place"];
  }
  const current = BUTTON_OF[menu.mode];
  const opened: Button[] = menu.mode === "off" ? ["Beacon"] : menu.mode !== "menu" ? ["Back"] : [];
  return [...opened, CYCLE[(CYCLE.indexOf(current as Button) + 1) % CYCLE.length]];
}

export interface XrInput {
  press(b: Button): void;
  talk(held: boolean): void;
  status(text: string): void;
}

export function xrController(ctx: PanelContext, view: SceneView, pointing: Pointing, input: XrInput): XrController {
  const { store } = ctx;
  return new XrController(
    view,
    {
      onPointer: (at) => pointing.move(at),
      onPress: (down) => {
        if (store.state.menu.mode === "hand") void pointing.xr(down);
        else input.talk(down);
      },
      onNextMode: () => {
        for (const b of gripPresses(store.state.menu)) input.press(b);
      },
      onStep: (_step, note) => input.status(note),
      onEnd: () => {
        view.placeTarget({ x: 0, y: 0, z: 0 }, 0);
        view.resize();
      },
    },
    document.getElementById("overlay") as HTMLElement,
  );
}
