// The paper samples the pointer every 0.1 s while the voice is active; t counts from voice onset.

import type { Schemas } from "./api";
import type { Vec3 } from "./frames";

/** A floor hit at ``t`` seconds since voice onset: the server's type. */
export type PointerSample = Schemas["PointerSample"];

export const PERIOD_S = 0.1;

export class PointerTrace {
  readonly samples: PointerSample[] = [];
  private next = 0; // index of the next 0.1 s slot

  constructor(private readonly onset: number) {} // seconds, the clock tick() is given

  /**
   * Offer the pointer's floor hit at time ``now`` (null: the ray misses the floor). One sample
   * per 0.1 s slot, stamped with the slot's time so that times always increase; a slot the
   * pointer was off the floor for is skipped, as is a slot already passed.
   */
  tick(now: number, at: Vec3 | null): void {
    const slot = Math.floor((now - this.onset) / PERIOD_S + 1e-6);
    if (slot < this.next) return;
    this.next = slot + 1;
    if (at) this.samples.push({ t: +(slot * PERIOD_S).toFixed(3), x: at.x, y: at.y, z: at.z });
  }
}
