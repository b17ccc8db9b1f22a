// The fleet controls: which robot a Go is for (the server's rule by default), and the route
// builder — beacons in the order they are added, driven as one navigation (POST /v1/routes).

import type { Api, Navigation, Robot, State } from "./api";
import { describeBeacon } from "./navigations";

const RULE = ""; // the select's value for "the server's rule"

export interface FleetHooks {
  api: Api;
  state: () => State;
  labelNames: () => Map<string, string>;
  say: (text: string) => void;
  fail: (e: Error) => void;
  /** The route being built, as beacon ids in order (the scene draws it). */
  drawRoute: (beaconIds: readonly string[]) => void;
}

export class FleetPanel {
  private stops: string[] = [];

  constructor(
    private select: HTMLSelectElement,
    private list: HTMLOListElement,
    private drive: HTMLButtonElement,
    private hooks: FleetHooks,
  ) {
    drive.addEventListener("click", () => void this.driveRoute());
  }

  /** The robot chosen for Go and routes, or undefined for the server's rule. */
  get robotId(): string | undefined {
    return this.select.value === RULE ? undefined : this.select.value;
  }

  /** One option per robot reporting a pose, keeping the choice while that robot is listed. */
  setRobots(robots: Robot[]): void {
    const ids = robots.map((r) => r.robot_id);
    const texts = robots.map((r) => (r.pose ? r.robot_id : `${r.robot_id} (not localised)`));
    const shown = [...this.select.options].slice(1).map((o) => o.text);
    if (texts.join("\n") === shown.join("\n")) return;
    const keep = this.select.value;
    const rule = new Option("nearest free robot (the server's rule)", RULE);
    this.select.replaceChildren(rule, ...ids.map((id, i) => new Option(texts[i], id)));
    this.select.value = ids.includes(keep) ? keep : RULE;
  }

  add(beaconId: string): void {
    if (this.stops[this.stops.length - 1] === beaconId) {
      this.hooks.say("that beacon is already the route's last stop");
      return;
    }
    this.stops.push(beaconId);
    this.paint();
  }

  /** Every beacon in the order it was made, as a spoken "go through all of them" does. */
  addAll(): void {
    this.stops = [...this.hooks.state().beacons].sort((a, b) => a.created_seq - b.created_seq).map((b) => b.id);
    this.paint();
  }

  clear(): void {
    this.stops = [];
    this.paint();
  }

  /** Beacons deleted since they were added leave the route. */
  sync(): void {
    const live = new Set(this.hooks.state().beacons.map((b) => b.id));
    const kept = this.stops.filter((id) => live.has(id));
    if (kept.length !== this.stops.length) {
      this.stops = kept;
      this.paint();
    }
  }

  async go(beaconId: string): Promise<Navigation | null> {
    try {
      const nav = await this.hooks.api.go(beaconId, this.robotId);
      this.hooks.say(
        `sending ${nav.robot_id ?? "a robot"} to the ${describeBeacon(beaconId, this.hooks.state(), this.hooks.labelNames())}`,
      );
      return nav;
    } catch (e) {
      this.hooks.fail(e as Error);
      return null;
    }
  }

  private async driveRoute(): Promise<void> {
    if (this.stops.length < 2) {
      this.hooks.say("a route needs two or more stops");
      return;
    }
    try {
      const nav = await this.hooks.api.route(this.stops, this.robotId);
      this.hooks.say(`${nav.robot_id ?? "a robot"} drives the route of ${nav.waypoints.length} stops`);
    } catch (e) {
      this.hooks.fail(e as Error);
    }
  }

  private paint(): void {
    const state = this.hooks.state(),
      names = this.hooks.labelNames();
    this.list.replaceChildren(
      ...this.stops.map((id, i) => {
        const li = document.createElement("li");
        li.textContent = `${describeBeacon(id, state, names)} `;
        const remove = document.createElement("button");
        remove.textContent = "Remove";
        remove.setAttribute("aria-label", `Remove stop ${i + 1} from the route`);
        remove.addEventListener("click", () => {
          this.stops.splice(i, 1);
          this.paint();
        });
        li.append(remove);
        return li;
      }),
    );
    this.drive.disabled = this.stops.length < 2;
    this.hooks.drawRoute(this.stops);
  }
}
