// The mouse, touch and pen on the page: hovering points, a click (or a tap) pins the floor spot
// and picks what is under it, a drag moves the camera — or, placing by hand, stands and turns a
// beacon; Talk held like a walkie-talkie button; the view's own buttons.

import type { Pointing } from "./pointing";
import type { SceneView } from "./scene";
import type { Store } from "./store";
import { $ } from "./dom";

const CLICK_PX = 6; // a press that moves less than this is a click (pick, point), more is a camera drag

export function bindPointer(view: SceneView, store: Store, pointing: Pointing, talk: (held: boolean) => void): void {
  const canvas = view.canvas;
  const placingByHand = () => store.state.menu.mode === "hand";
  let down: { x: number; y: number } | null = null;
  canvas.addEventListener("pointermove", (e) => {
    if (!e.buttons && e.pointerType === "mouse" && !store.state.pinned)
      pointing.move(view.floorAt(e.clientX, e.clientY));
    else if (placingByHand() && e.buttons) pointing.move(view.floorAt(e.clientX, e.clientY)); // the beacon turns with the drag
  });
  canvas.addEventListener("pointerdown", (e) => {
    down = { x: e.clientX, y: e.clientY };
    if (placingByHand()) pointing.press(e.clientX, e.clientY);
  });
  canvas.addEventListener("pointerup", (e) => {
    if (placingByHand()) {
      down = null;
      void pointing.aim(view.floorAt(e.clientX, e.clientY));
      return;
    }
    if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > CLICK_PX) return;
    down = null;
    // pointing comes first: the spot is pinned even on a beacon or the robot, which is also inspected
    pointing.move(view.floorAt(e.clientX, e.clientY), true);
    const hit = view.pick(e.clientX, e.clientY);
    if (hit) store.dispatch({ type: "picked", picked: hit });
  });
  // the pointer stays where it last rested on the floor while Talk is held
  const button = $("talk");
  button.addEventListener("pointerdown", (e) => {
    button.setPointerCapture(e.pointerId);
    talk(true);
  });
  for (const up of ["pointerup", "pointercancel"]) button.addEventListener(up, () => talk(false));
  $("top-view").addEventListener("click", () => view.topView());
  $("reset-view").addEventListener("click", () => view.resetView());
  const layers = () =>
    view.showLayers(($("layer-map") as HTMLInputElement).checked, ($("layer-path") as HTMLInputElement).checked);
  $("layer-map").addEventListener("change", layers);
  $("layer-path").addEventListener("change", layers);
  $("sheet-toggle").addEventListener("click", () => {
    const open = $("panel").classList.toggle("collapsed") === false;
    $("sheet-toggle").setAttribute("aria-expanded", String(open));
    $("sheet-toggle").textContent = open ? "Hide menu" : "Show menu";
  });
}
