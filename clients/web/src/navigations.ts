// The Navigations panel: the robot's recent goals, their status, and Cancel while one is open.

import type { Navigation, State } from "./api";
import type { PanelContext } from "./context";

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
    private ctx: PanelContext,
  ) {
    ctx.store.subscribe((st, a, before) => {
      if (a.type === "event" && a.event.type.startsWith("Navigation")) void this.refresh();
      if (st.navigations !== before.navigations || st.labelNames !== before.labelNames) this.paint();
    });
  }

  async refresh(): Promise<void> {
    try {
      this.ctx.store.dispatch({ type: "navigations", navigations: await this.ctx.api.navigations() });
    } catch {
      /* kept as shown: the next event refreshes it */
    }
  }

  private paint(): void {
    const { navigations, room, labelNames } = this.ctx.store.state;
    this.list.replaceChildren();
    for (const n of navigations.slice(0, 10)) {
      // the server lists the newest first
      const li = document.createElement("li");
      li.textContent = `${describeNavigation(n, room, labelNames)} `;
      if (!DONE.has(n.status) && !n.cancel_requested) {
        const b = document.createElement("button");
        b.textContent = "Cancel";
        b.addEventListener("click", () => void this.ctx.api.cancel(n.id).catch((e) => this.ctx.notices.fail(e)));
        li.append(b);
      }
      this.list.append(li);
    }
  }
}
