// The inspector: a beacon's, label's or robot's fields — in the target frame (the API's Unity
// axes) and in the robot's map frame (ROS) — and a beacon's pose as a PoseStamped to copy.

import type { Robot, State } from "./api";
import { IDENTITY, poseStampedYaml, rosYawDeg, targetToMap, yawDeg, type RosTransform } from "./frames";
import { conditionText } from "./robotstatus";
import type { Store } from "./store";

export type Picked = { kind: "beacon" | "label" | "robot"; id: string };

const f = (v: number, digits = 3) => (Math.round(v * 10 ** digits) / 10 ** digits + 0).toFixed(digits);

/** The rows shown for a picked object, and the YAML to copy (beacons only). */
export function inspect(
  p: Picked,
  state: State,
  robots: Robot[],
  mapFromTarget: RosTransform | null,
): { title: string; rows: [string, string][]; note: string | null; yaml: string | null } | null {
  const labelName = (id: string | null) =>
    id ? (state.labels.find((l) => l.id === id)?.name ?? "(deleted place)") : "none";
  const mapNote = "map";
  const note = mapFromTarget
    ? null
    : "map ← target is taken as identity (the default) until the robot's daemon reports its map";
  const inMap = (
    position: { x: number; y: number; z: number },
    rotation: { x: number; y: number; z: number; w: number },
  ) => {
    const m = targetToMap(position, rotation, mapFromTarget ?? IDENTITY);
    return { m, text: `x ${f(m.position.x)}, y ${f(m.position.y)}, yaw ${f(rosYawDeg(m.orientation), 1)}°` };
  };
  if (p.kind === "beacon") {
    const b = state.beacons.find((x) => x.id === p.id);
    if (!b) return null;
    const { m, text } = inMap(b.position, b.rotation);
    return {
      title: `Beacon facing ${labelName(b.label_id)}`,
      rows: [
        ["id", b.id],
        ["faces", labelName(b.label_id)],
        ["target", `x ${f(b.position.x)}, z ${f(b.position.z)}, yaw ${f(yawDeg(b.rotation), 1)}°`],
        [mapNote, text],
        ["version", String(b.version)],
        ["made by", b.created_by],
        ...robots.flatMap((r) =>
          r.unreachable
            .filter((u) => u.beacon_id === b.id)
            .map((u) => [`${r.robot_id} cannot go`, u.why] as [string, string]),
        ),
      ],
      note,
      yaml: poseStampedYaml("map", m),
    };
  }
  if (p.kind === "label") {
    const l = state.labels.find((x) => x.id === p.id);
    if (!l) return null;
    const facing = state.beacons.filter((b) => b.label_id === l.id).length;
    return {
      title: `Place “${l.name}”`,
      rows: [
        ["id", l.id],
        ["aliases", l.aliases.join(", ") || "none"],
        ["target", `x ${f(l.position.x)}, y ${f(l.position.y)}, z ${f(l.position.z)}`],
        ["beacons facing it", String(facing)],
        ["version", String(l.version)],
      ],
      note: null,
      yaml: null,
    };
  }
  const r = robots.find((x) => x.robot_id === p.id);
  if (!r) return null;
  const condition = conditionText(r);
  const where: [string, string][] = r.pose
    ? [
        ["target", `x ${f(r.pose.position.x)}, z ${f(r.pose.position.z)}, yaw ${f(yawDeg(r.pose.rotation), 1)}°`],
        [mapNote, inMap(r.pose.position, r.pose.rotation).text],
        ["pose age", `${f(r.age_s ?? 0, 1)} s`],
      ]
    : [["pose", "none yet"]];
  return {
    title: `Robot ${r.robot_id}`,
    rows: [
      ...where,
      ["navigation", r.navigation?.status ?? "none"],
      ...(condition ? [["condition", condition] as [string, string]] : []),
    ],
    note,
    yaml: null,
  };
}

/** A button under the inspector's rows: what can be done with the picked object. */
export type Action = { label: string; run: () => void };

export class Inspector {
  constructor(private box: HTMLElement) {}

  show(view: ReturnType<typeof inspect>, actions: Action[] = []): void {
    this.box.hidden = !view;
    if (!view) return;
    const h = document.createElement("h2");
    h.textContent = view.title;
    const dl = document.createElement("dl");
    for (const [k, v] of view.rows) {
      const dt = document.createElement("dt");
      dt.textContent = k;
      const dd = document.createElement("dd");
      dd.textContent = v;
      dl.append(dt, dd);
    }
    this.box.replaceChildren(h, dl);
    if (actions.length) {
      const row = document.createElement("div");
      row.className = "actions";
      for (const a of actions) {
        const b = document.createElement("button");
        b.textContent = a.label;
        b.addEventListener("click", a.run);
        row.append(b);
      }
      this.box.append(row);
    }
    if (view.note) {
      const p = document.createElement("p");
      p.className = "hint";
      p.textContent = view.note;
      this.box.append(p);
    }
    const yaml = view.yaml;
    if (yaml) {
      const pre = document.createElement("pre");
      pre.textContent = yaml;
      // it scrolls sideways on a narrow panel: a keyboard must reach it to scroll it (axe:
      // scrollable-region-focusable), and a screen reader hears what it is
      pre.tabIndex = 0;
      pre.setAttribute("aria-label", "the beacon as a ROS PoseStamped, YAML");
      const copy = document.createElement("button");
      copy.textContent = "Copy as ROS PoseStamped";
      copy.addEventListener("click", () => void this.copy(yaml, pre, copy));
      this.box.append(pre, copy);
    }
  }

  private async copy(text: string, pre: HTMLElement, button: HTMLButtonElement): Promise<void> {
    try {
      await navigator.clipboard.writeText(text);
      button.textContent = "Copied";
    } catch {
      // no clipboard permission (plain http, some browsers): select the text for Ctrl+C
      getSelection()?.selectAllChildren(pre);
      button.textContent = "Selected: press Ctrl+C";
    }
  }
}

/** map ← target of the first robot that reported a map (null: none did; the inspector says identity). */
function mapFromTarget(robots: Robot[]): RosTransform | null {
  return robots.find((r) => r.map)?.map?.map_from_target ?? null;
}

/** The inspector shows the pick, as the room, the robots (a robot picked) or the Go choice change. */
export function bindInspector(store: Store, inspector: Inspector, actions: (p: Picked) => Action[]): void {
  store.subscribe((s, _a, before) => {
    const p = s.picked;
    const changed =
      p !== before.picked ||
      s.room !== before.room ||
      s.robotId !== before.robotId ||
      (p?.kind === "robot" && s.robots !== before.robots);
    if (!changed) return;
    inspector.show(p ? inspect(p, s.room, s.robots, mapFromTarget(s.robots)) : null, p ? actions(p) : []);
  });
}
