// The fleet controls: which robot a Go is for (the server's rule by default), and the route
// builder — beacons in the order they are added, driven as one navigation (POST /v1/routes).

import type { Navigation, Robot } from "./api";
import type { PanelContext } from "./context";
import { describeBeacon } from "./navigations";

const RULE = ""; // the select's value for "the server's rule"

export class FleetPanel {
  constructor(
    private select: HTMLSelectElement,
    private list: HTMLOListElement,
    private drive: HTMLButtonElement,
    private ctx: PanelContext,
  ) {
    drive.addEventListener("click", () => void this.driveRoute());
    select.addEventListener("change", () => ctx.store.dispatch({ type: "robotChosen", robotId: this.chosen() }));
    ctx.store.subscribe((s, _a, before) => {
      if (s.robots !== before.robots) this.setRobots(s.robots);
      if (s.stops !== before.stops || s.labelNames !== before.labelNames) this.paint();
    });
  }

  private chosen(): string | undefined {
    return this.select.value === RULE ? undefined : this.select.value;
  }

  /** One option per robot reporting a pose, keeping the choice while that robot is listed. */
  private setRobots(robots: Robot[]): void {
    const ids = robots.map((r) => r.robot_id);
    const texts = robots.map((r) => (r.pose ? r.robot_id : `${r.robot_id} (not localised)`));
    const shown = [...this.select.options].slice(1).map((o) => o.text);
    if (texts.join("\n") === shown.join("\n")) return;
    const keep = this.select.value;
    const rule = new Option("nearest free robot (the server's rule)", RULE);
    this.select.replaceChildren(rule, ...ids.map((id, i) => new Option(texts[i], id)));
    this.select.value = ids.includes(keep) ? keep : RULE;
    if (this.chosen() !== this.ctx.store.state.robotId)
      this.ctx.store.dispatch({ type: "robotChosen", robotId: this.chosen() });
  }

  private get stops(): string[] {
    return this.ctx.store.state.stops;
  }

  private setStops(stops: string[]): void {
    this.ctx.store.dispatch({ type: "stops", stops });
  }

  add(beaconId: string): void {
    if (this.stops[this.stops.length - 1] === beaconId) {
      this.ctx.notices.say("that beacon is already the route's last stop");
      return;
    }
    this.setStops([...this.stops, beaconId]);
  }

  /** Every beacon in the order it was made, as a spoken "go through all of them" does. */
  addAll(): void {
    const beacons = [...this.ctx.store.state.room.beacons];
    this.setStops(beacons.sort((a, b) => a.created_seq - b.created_seq).map((b) => b.id));
  }

  clear(): void {
    this.setStops([]);
  }

  async go(beaconId: string): Promise<Navigation | null> {
    const { api, store, notices } = this.ctx;
    try {
      const nav = await api.go(beaconId, store.state.robotId);
      const s = store.state;
      notices.say(`sending ${nav.robot_id ?? "a robot"} to the ${describeBeacon(beaconId, s.room, s.labelNames)}`);
      return nav;
    } catch (e) {
      notices.fail(e as Error);
      return null;
    }
  }

  private async driveRoute(): Promise<void> {
    const { api, store, notices } = this.ctx;
    if (this.stops.length < 2) {
      notices.say("a route needs two or more stops");
      return;
    }
    try {
      const nav = await api.route(this.stops, store.state.robotId);
      notices.say(`${nav.robot_id ?? "a robot"} drives the route of ${nav.waypoints.length} stops`);
    } catch (e) {
      notices.fail(e as Error);
    }
  }

  private paint(): void {
    const { room, labelNames } = this.ctx.store.state;
    this.list.replaceChildren(
      ...this.stops.map((id, i) => {
        const li = document.createElement("li");
        li.textContent = `${describeBeacon(id, room, labelNames)} `;
        const remove = document.createElement("button");
        remove.textContent = "Remove";
        remove.setAttribute("aria-label", `Remove stop ${i + 1} from the route`);
        remove.addEventListener("click", () => this.setStops(this.stops.filter((_, j) => j !== i)));
        li.append(remove);
        return li;
      }),
    );
    this.drive.disabled = this.stops.length < 2;
  }
}
