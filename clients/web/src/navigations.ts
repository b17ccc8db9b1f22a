// The Navigations panel: the robot's recent goals, their status, and Cancel while one is open.

import type { Api, Navigation, State } from "./api";

export const DONE = new Set(["succeeded", "failed", "canceled", "replaced", "rejected", "sent"]);

export function describeBeacon(id: string, state: State, labelNames: Map<string, string>): string {
  const beacon = state.beacons.find((b) => b.id === id);
  return beacon?.label_id ? `beacon facing ${labelNames.get(beacon.label_id) ?? "?"}` : `beacon ${id.slice(0, 8)}`;
}

export function describeNavigation(n: Navigation, state: State, labelNames: Map<string, string>): string {
  const stops = n.waypoints.length;
  const to = stops
    ? `route of ${stops} stops, ending at ${describeBeacon(n.beacon_id, state, labelNames)}`
    : describeBeacon(n.beacon_id, state, labelNames);
  const remaining = n.feedback?.distance_remaining_m,
    stop = n.feedback?.waypoint;
  const at = stops && typeof stop === "number" ? `, stop ${stop + 1} of ${stops}` : "";
  const left = typeof remaining === "number" ? `, ${remaining.toFixed(1)} m to go` : "";
  const recoveries = n.feedback?.recoveries;
  const stuck =
    typeof recoveries === "number" && recoveries > 0 ? `, ${recoveries} recover${recoveries === 1 ? "y" : "ies"}` : "";
  const why = n.status === "failed" && n.error_msg ? ` (${n.error_msg})` : "";
  const chosen = n.chosen ? ` — ${n.chosen}` : ""; // the server's choice, where the Go named no robot
  return `${n.robot_id ?? "robot"} → ${to}: ${n.status}${n.status === "active" ? at + left + stuck : why}${chosen}`;
}

export class NavigationsPanel {
  constructor(
    private list: HTMLElement,
    private api: Api,
    private fail: (e: Error) => void,
    private listed: (navs: Navigation[]) => void = () => {},
  ) {}

  async refresh(state: State, labelNames: Map<string, string>): Promise<void> {
    let navs: Navigation[];
    try {
      navs = await this.api.navigations();
    } catch {
      return;
    } // kept as shown: the next event refreshes it
    this.listed(navs);
    this.list.replaceChildren();
    for (const n of navs.slice(0, 10)) {
      // the server lists the newest first
      const li = document.createElement("li");
      li.textContent = `${describeNavigation(n, state, labelNames)} `;
      if (!DONE.has(n.status) && !n.cancel_requested) {
        const b = document.createElement("button");
        b.textContent = "Cancel";
        b.addEventListener("click", () => void this.api.cancel(n.id).catch((e) => this.fail(e)));
        li.append(b);
      }
      this.list.append(li);
    }
  }
}
