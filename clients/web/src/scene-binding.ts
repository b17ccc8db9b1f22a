// The 3D scene as a view of the store: each part is redrawn when the state it shows changes.

import { IDENTITY } from "./frames";
import { DONE } from "./navigations";
import { ROUTE_DRIVEN, ROUTE_PLANNED, type SceneView } from "./scene";
import { candidate, type ClientState, type Store } from "./store";

function sameCandidate(a: ClientState, b: ClientState): boolean {
  return a.pointer === b.pointer && a.menu.mode === b.menu.mode && a.handFrom === b.handFrom;
}

export function bindScene(store: Store, view: SceneView): void {
  let driven = new Set<string>();
  store.subscribe((s, action, before) => {
    if (s.room !== before.room) {
      if (s.room.labels !== before.room.labels) view.setLabels(s.room.labels);
      view.setBeacons(s.room.beacons, s.labelNames);
    }
    if (s.signedIn && !before.signedIn) view.show(); // the page renders from now on
    if (s.robots !== before.robots) {
      view.setRobots(s.robots);
      for (const r of s.robots) view.maps.showPath(r.robot_id, r.path, r.map?.map_from_target ?? IDENTITY);
      view.invalidate();
    }
    if (action.type === "map") {
      view.maps.showMap(action.robotId, action.map, action.cells);
      view.render(); // now, not at the next frame: the arrival-to-drawn time is the page's own
    }
    if (s.pointer !== before.pointer && s.pointer) view.showCursor(s.pointer);
    if (!sameCandidate(s, before)) {
      const c = candidate(s);
      view.showCandidate(c?.position ?? null, c?.rotation);
    }
    if (s.picked !== before.picked) view.highlight(s.picked);
    if (s.menu.taken !== before.menu.taken) view.select(s.menu.taken);
    if (s.asked !== before.asked) view.showAsked(s.asked);
    if (s.menu.mode !== before.menu.mode) view.controls.enabled = s.menu.mode !== "hand"; // a drag places by hand
    if (s.stops !== before.stops || s.room !== before.room) {
      const at = new Map(s.room.beacons.map((b) => [b.id, b.position]));
      view.showRoute(
        "builder",
        s.stops.flatMap((id) => at.get(id) ?? []),
        ROUTE_PLANNED,
      );
    }
    if (s.navigations !== before.navigations) {
      // routes being driven: their stops (the poses they were given) joined on the floor until they end
      const open = s.navigations.filter((n) => n.waypoints.length > 1 && !DONE.has(n.status));
      for (const id of driven) if (!open.some((n) => n.id === id)) view.showRoute(id, [], ROUTE_DRIVEN);
      for (const n of open)
        view.showRoute(
          n.id,
          n.waypoints.map((w) => w.pose.position),
          ROUTE_DRIVEN,
        );
      driven = new Set(open.map((n) => n.id));
    }
  });
}
