// Placing a beacon by hand, the study's manual condition (the role the paper's gesture baseline
// plays): press on the floor where the robot should stand, drag toward where it should face and
// release — or release where you pressed and then point (click, or Enter) where it should face.
// A click on a beacon takes it; the next placement then moves it there (an Edit). No speech.

import { facing, type Quat, type Vec3 } from "./frames";

/** Shorter drags than this set no heading (a hand shakes; a heading from 2 cm is a guess). */
export const MIN_AIM_M = 0.15;
/** A press on the floor this close to a beacon selects it (a ray, not a mouse: a hand's width). */
export const SELECT_M = 0.3;

/** The beacon nearest ``at`` across the floor within ``within`` metres, or null. */
export function beaconNear<B extends { id: string; position: Vec3 }>(
  beacons: B[],
  at: Vec3,
  within = SELECT_M,
): B | null {
  let best: B | null = null,
    bestD = within;
  for (const b of beacons) {
    const d = Math.hypot(b.position.x - at.x, b.position.z - at.z);
    if (d <= bestD) {
      best = b;
      bestD = d;
    }
  }
  return best;
}

/** The beacon a placement in progress would make: at the pressed spot, facing ``to`` once far
 * enough (null: nothing pending, or no heading yet). */
export function preview(from: Vec3 | null, to: Vec3): { position: Vec3; rotation: Quat } | null {
  if (!from || Math.hypot(to.x - from.x, to.z - from.z) < MIN_AIM_M) return null;
  return { position: from, rotation: facing(from, to) };
}

/** ``seconds``: the gesture's press to release (or to the click that set the heading): the
 * manual condition's generation time, as the paper times the gesture baseline. */
export interface Placed {
  position: Vec3;
  rotation: Quat;
  beaconId: string | null;
  seconds: number;
}

export class HandPlacement {
  private at: Vec3 | null = null;
  private beaconId: string | null = null;
  private pressedAt = 0; // performance.now() at the press, ms

  constructor(private now: () => number = () => performance.now()) {}

  /** Where the beacon will stand while its heading is still to be set, or null. */
  get pending(): Vec3 | null {
    return this.at;
  }

  /** The beacon taken to be moved by the next placement, or null (a new one is placed). */
  get taken(): string | null {
    return this.beaconId;
  }

  take(beaconId: string): void {
    this.beaconId = beaconId;
  }

  /** The press: where the beacon will stand. */
  press(at: Vec3): void {
    this.at = { x: at.x, y: 0, z: at.z };
    this.pressedAt = this.now();
  }

  /** The release, or a click or Enter while the heading is pending: placed when ``to`` is far
   * enough from the spot to face it; else it keeps waiting for a heading. */
  aim(to: Vec3): Placed | null {
    const from = this.at;
    if (!from || Math.hypot(to.x - from.x, to.z - from.z) < MIN_AIM_M) return null;
    const seconds = Math.round(this.now() - this.pressedAt) / 1000;
    const placed = { position: from, rotation: facing(from, to), beaconId: this.beaconId, seconds };
    this.cancel();
    return placed;
  }

  cancel(): void {
    this.at = null;
    this.beaconId = null;
  }
}
