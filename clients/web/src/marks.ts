// The room from above for the experimenter: the stage's target marks (the paper's taped spots,
// with the heading each asks for), the places, and the beacons the running trial has made, each
// beacon joined to the mark it is scored against. Image-target frame, Unity axes: the page's
// right is +x, its up is +z (forward), so the drawing reads as the floor seen from above.

import type { Beacon, Label, Study, Trial } from "./api";
import { yawDeg } from "./frames";

type Stage = Study["stages"][number];

export interface Mark {
  x: number;
  z: number;
  yawDeg: number;
  index: number;
}
export interface Spot {
  x: number;
  z: number;
  yawDeg: number;
  id: string;
  target: number | null;
}
export interface Place {
  x: number;
  z: number;
  name: string;
}
export interface TopView {
  viewBox: [number, number, number, number];
  marks: Mark[];
  beacons: Spot[];
  places: Place[];
}

const MARGIN_M = 0.6;
const NAME_M = 1.2; // room right of the rightmost place for its name

/** What the top view draws: ``trial``'s scoring pairs a beacon with its mark (null: spare). */
export function topView(stage: Stage, beacons: Beacon[], labels: Label[], trial: Trial | null): TopView {
  const marks = stage.targets.map((t, index) => ({ x: t.position.x, z: t.position.z, yawDeg: t.yaw_deg, index }));
  const scored = new Map(
    (trial?.metrics.targets ?? []).flatMap((t) => (t.beacon_id ? [[t.beacon_id, t.target] as const] : [])),
  );
  const spots = beacons.map((b) => ({
    x: b.position.x,
    z: b.position.z,
    yawDeg: yawDeg(b.rotation),
    id: b.id,
    target: scored.get(b.id) ?? null,
  }));
  const places = labels.map((l) => ({ x: l.position.x, z: l.position.z, name: l.name }));
  const xs = [...marks, ...spots, ...places].map((p) => p.x),
    zs = [...marks, ...spots, ...places].map((p) => p.z);
  const names = places.length ? Math.max(...places.map((p) => p.x)) + NAME_M : -Infinity;
  const [x0, x1] = [Math.min(0, ...xs) - MARGIN_M, Math.max(Math.max(0, ...xs) + MARGIN_M, names)];
  const [z0, z1] = [Math.min(0, ...zs) - MARGIN_M, Math.max(0, ...zs) + MARGIN_M];
  // SVG's y grows downward: the drawing's y is -z, so forward is up
  return { viewBox: [x0, -z1, x1 - x0, z1 - z0], marks, beacons: spots, places };
}

/** The tip of a heading arrow ``length`` metres from (x, z), in drawing coordinates (y = -z). */
export function arrowTip(x: number, z: number, yawDeg: number, length: number): [number, number] {
  const yaw = (yawDeg * Math.PI) / 180; // Unity yaw: 0 faces +z, 90 faces +x
  return [x + length * Math.sin(yaw), -(z + length * Math.cos(yaw))];
}

const SVG = "http://www.w3.org/2000/svg";

function el(name: string, attrs: Record<string, string | number>, text?: string): SVGElement {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

function arrow(x: number, z: number, yawDeg: number, cls: string): SVGElement {
  const [tx, ty] = arrowTip(x, z, yawDeg, 0.35);
  return el("line", { x1: x, y1: -z, x2: tx, y2: ty, class: cls });
}

/** Draws ``view`` into ``svg`` (replacing what it held), with a text alternative for screen readers. */
export function drawTopView(svg: SVGSVGElement, view: TopView): void {
  svg.setAttribute("viewBox", view.viewBox.map((v) => v.toFixed(2)).join(" "));
  const parts: SVGElement[] = [el("title", { id: `${svg.id}-title` }, describe(view))];
  parts.push(el("circle", { cx: 0, cy: 0, r: 0.08, class: "origin" }));
  for (const p of view.places) {
    parts.push(el("rect", { x: p.x - 0.06, y: -p.z - 0.06, width: 0.12, height: 0.12, class: "place" }));
    parts.push(el("text", { x: p.x + 0.1, y: -p.z + 0.05, class: "place-name" }, p.name));
  }
  for (const m of view.marks) {
    parts.push(el("circle", { cx: m.x, cy: -m.z, r: 0.15, class: "mark" }), arrow(m.x, m.z, m.yawDeg, "mark-heading"));
    parts.push(el("text", { x: m.x - 0.05, y: -m.z + 0.05, class: "mark-number" }, String(m.index + 1)));
  }
  for (const b of view.beacons) {
    const mark = b.target === null ? undefined : view.marks[b.target];
    if (mark) parts.push(el("line", { x1: mark.x, y1: -mark.z, x2: b.x, y2: -b.z, class: "error" }));
    parts.push(el("circle", { cx: b.x, cy: -b.z, r: 0.09, class: mark ? "beacon" : "beacon spare" }));
    parts.push(arrow(b.x, b.z, b.yawDeg, "beacon-heading"));
  }
  svg.replaceChildren(...parts);
}

/** The drawing in words: what a screen reader says of it. */
export const plural = (n: number, one: string, many = `${one}s`) => `${n} ${n === 1 ? one : many}`;

export function describe(view: TopView): string {
  const marks = plural(view.marks.length, "target mark");
  const scored = view.beacons.filter((b) => b.target !== null).length;
  const spare = view.beacons.length - scored;
  return `The room from above: ${marks}, ${view.beacons.length} beacons (${scored} on a mark, ${spare} spare), ${view.places.length} places`;
}
