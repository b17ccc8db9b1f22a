// The hand menu drawn from the store: only the buttons the state offers, the mode's own pressed,
// everything disabled while a command is in flight, the line saying what to do now.

import type { Button } from "./menu";
import type { ClientState, Store } from "./store";
import { $ } from "./dom";

function paint({ menu }: ClientState): void {
  const offered = new Set(menu.buttons);
  for (const b of document.querySelectorAll<HTMLButtonElement>("#menu button")) {
    const name = b.dataset.b as Button;
    const active =
      (name === "Add" && menu.mode === "add") ||
      (name === "Edit" && ["take", "place"].includes(menu.mode)) ||
      (name === "Go" && menu.mode === "go") ||
      (name === "Delete" && menu.mode === "delete") ||
      (name === "Place" && menu.mode === "hand");
    b.setAttribute("aria-pressed", String(active));
    b.disabled = menu.busy || (!offered.has(name) && !active);
    b.hidden = !offered.has(name) && !active; // only what can be pressed now, and the mode one is in
  }
  $("undo").toggleAttribute("disabled", menu.busy);
  $("mode").textContent = menu.label;
  // a manual trial uses no speech: the microphone's controls are not offered
  const spoken = menu.condition !== "manual";
  for (const id of ["talk", "calibrate", "talk-hint"]) $(id).hidden = !spoken;
}

export function bindMenu(store: Store, press: (b: Button) => void): void {
  for (const b of document.querySelectorAll<HTMLButtonElement>("#menu button"))
    b.addEventListener("click", () => press(b.dataset.b as Button));
  store.subscribe((s, _a, before) => {
    if (s.menu !== before.menu) paint(s);
  });
  paint(store.state);
}
