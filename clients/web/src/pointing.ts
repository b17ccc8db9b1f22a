// Pointing and placing by hand: the floor spot a command points at (hover, a click or tap that
// pins it, the arrow keys, an XR ray), and the study's manual condition — press where the beacon
// stands, drag (or point again) toward where it faces, release — from a mouse, Enter or a trigger.

import type { PanelContext } from "./context";
import { yawDeg, type Vec3 } from "./frames";
import { HandPlacement, beaconNear } from "./hand";
import type { HistoryPanel } from "./history";
import type { SceneView } from "./scene";

export class Pointing {
  private hand = new HandPlacement();
  private xrSelecting = false; // the trigger press being held selected a beacon (manual, in AR)

  constructor(
    private ctx: PanelContext,
    private view: SceneView,
    private history: HistoryPanel,
  ) {
    ctx.store.subscribe((s, _a, before) => {
      if (s.menu.mode !== before.menu.mode && s.menu.mode !== "hand") {
        this.hand.cancel();
        this.syncHand();
      }
    });
  }

  /** The floor spot a command points at now (null: off the floor, the pointer stays where it last rested). */
  move(at: Vec3 | null, pin?: boolean): void {
    if (at) this.ctx.store.dispatch({ type: "pointed", at, pin });
  }

  /** Arrow keys, screen-relative: "up" moves away from the camera along the floor. */
  step([dx, dz]: [number, number], step: number): void {
    const from = this.ctx.store.state.pointer ?? this.centre() ?? { x: 0, y: 0, z: 0 };
    const { right, forward } = this.view.floorAxes();
    const x = from.x + step * (dx * right.x + dz * forward.x),
      z = from.z + step * (dx * right.z + dz * forward.z);
    this.move({ x: Math.round(x * 1000) / 1000, y: 0, z: Math.round(z * 1000) / 1000 }, true);
  }

  /** Where a command would land before the mouse has moved: the floor at the screen's centre. */
  centre(): Vec3 | null {
    return this.view.floorAt(innerWidth / 2, innerHeight / 2);
  }

  /** The store learns where a placement in progress stands (the scene draws it turning with the pointer). */
  private syncHand(): void {
    if (this.hand.pending !== this.ctx.store.state.handFrom)
      this.ctx.store.dispatch({ type: "handFrom", at: this.hand.pending });
  }

  /** A press on the scene in Place mode: on a beacon it takes it, on the floor it is where one stands. */
  press(x: number, y: number): void {
    const at = this.view.floorAt(x, y);
    if (!at || this.hand.pending) return; // pending: the heading is awaited, this press sets it on release
    const hit = this.view.pick(x, y);
    if (hit?.kind === "beacon" && !this.hand.taken) {
      this.hand.take(hit.id);
      this.ctx.notices.say("took the beacon: press where it should stand and drag toward where it faces");
      return;
    }
    this.hand.press(at);
    this.syncHand();
    this.move(at);
  }

  /** The controller's trigger (or a pinch) in the manual condition, at the ray's floor point: a
   * press on a beacon selects it, a press elsewhere is where it stands; the drag turns it; the
   * release confirms (placed, or the selected beacon moved there). */
  async xr(down: boolean): Promise<void> {
    const at = this.ctx.store.state.pointer;
    if (down) {
      this.xrSelecting = false;
      if (!at || this.hand.pending) return;
      const near = this.hand.taken ? null : beaconNear(this.ctx.store.state.room.beacons, at);
      if (near) {
        this.hand.take(near.id);
        this.xrSelecting = true; // this press selected: its release confirms nothing
        this.ctx.store.dispatch({ type: "picked", picked: { kind: "beacon", id: near.id } });
        this.ctx.notices.say("took the beacon: press where it should stand, drag toward where it faces, release");
        return;
      }
      this.hand.press(at);
      this.syncHand();
      return;
    }
    if (this.xrSelecting) {
      this.xrSelecting = false;
      return;
    }
    await this.aim(at);
  }

  /** Enter on the scene: the first places at the cursor, the second faces the cursor. */
  key(): void {
    const at = this.ctx.store.state.pointer;
    if (!at) return;
    if (!this.hand.pending) {
      this.hand.press(at);
      this.syncHand();
      this.ctx.notices.say("now move the cursor to where it faces and press Enter");
      return;
    }
    void this.aim(at);
  }

  /** The release (or a second click or Enter): placed, or the taken beacon moved, once it faces somewhere. */
  async aim(to: Vec3 | null): Promise<void> {
    if (!to) return;
    const p = this.hand.aim(to);
    this.syncHand();
    if (!p) {
      if (this.hand.pending) this.ctx.notices.say("now point where it faces (click there, or drag from the spot)");
      return;
    }
    try {
      const { api } = this.ctx;
      const b = p.beaconId
        ? await api.moveBeacon(p.beaconId, p.position, p.rotation, p.seconds)
        : await api.placeBeacon(p.position, p.rotation, p.seconds);
      this.history.changed();
      const where = `(${b.position.x.toFixed(2)}, ${b.position.z.toFixed(2)}) facing ${yawDeg(b.rotation).toFixed(0)}°`;
      this.ctx.notices.say(`${p.beaconId ? "moved" : "placed"} a beacon at ${where}`);
    } catch (e) {
      this.ctx.notices.fail(e as Error);
    }
  }
}
