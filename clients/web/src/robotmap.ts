// The robot's map and planned path on the floor: an occupancy grid (nav_msgs/OccupancyGrid, map
// frame, ROS axes) laid through map ← target onto the target frame, and the plan as a line.

import { DataTexture, DoubleSide, Group, Line, LineBasicMaterial, BufferGeometry, BufferAttribute, Mesh, MeshBasicMaterial, NearestFilter, PlaneGeometry } from "three";
import type { RobotMapInfo, RobotPath } from "./api";
import { unityToThree, type Quat, type RosTransform, type Vec3 } from "./frames";

const FREE = [150, 170, 200, 46], OCCUPIED = [235, 92, 92, 235], UNKNOWN = [0, 0, 0, 0]; // RGBA
const PATH = 0xffd166;

const qmul = (a: Quat, b: Quat): Quat => ({
  w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
  x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
  y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
  z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
});
const conj = (q: Quat): Quat => ({ x: -q.x, y: -q.y, z: -q.z, w: q.w });
const rotate = (q: Quat, v: Vec3): Vec3 => { const r = qmul(qmul(q, { ...v, w: 0 }), conj(q)); return { x: r.x, y: r.y, z: r.z }; };

/** A map-frame point (ROS axes) in the target frame (Unity axes): target ← map is map ← target inverted. */
export function mapToTarget(p: Vec3, mapFromTarget: RosTransform): Vec3 {
  const t = mapFromTarget.translation;
  const ros = rotate(conj(mapFromTarget.rotation), { x: p.x - t.x, y: p.y - t.y, z: p.z - t.z });
  return { x: -ros.y, y: ros.z, z: ros.x }; // ROS (x, y, z) = Unity (z, −x, y)
}

/** The cells of a reported map: base64 → zlib inflate (the browser's own) → int8, row 0 at the origin. */
export async function decodeCells(data: string): Promise<Int8Array> {
  const packed = Uint8Array.from(atob(data), (c) => c.charCodeAt(0));
  const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Int8Array(await new Response(stream).arrayBuffer());
}

/** The grid as RGBA pixels, row 0 first (a texture's bottom row: v grows with the map's y). */
export function paint(cells: Int8Array): Uint8Array<ArrayBuffer> {
  const out = new Uint8Array(cells.length * 4);
  for (let i = 0; i < cells.length; i++) {
    const v = cells[i];
    out.set(v < 0 ? UNKNOWN : v >= 65 ? OCCUPIED : FREE, i * 4); // 65: Nav2's lethal reading
  }
  return out;
}

export class RobotMapLayer {
  readonly group = new Group();
  readonly paths = new Group();
  private grids = new Map<string, { digest: string; mesh: Group }>();
  private lines = new Map<string, { key: string; line: Line }>();

  constructor() { this.group.name = "robot maps"; this.paths.name = "robot paths"; }

  digest(robotId: string): string | null { return this.grids.get(robotId)?.digest ?? null; }

  /** Lay ``cells`` (``info``'s grid) on the floor, replacing the robot's previous map. */
  showMap(robotId: string, info: RobotMapInfo, cells: Int8Array): void {
    const old = this.grids.get(robotId);
    if (old) { this.group.remove(old.mesh); disposeAll(old.mesh); }
    const { width, height, resolution, origin, map_from_target: mft } = info;
    const texture = new DataTexture(paint(cells), width, height); // row 0 at v = 0: the grid's own order
    texture.magFilter = NearestFilter; // cells stay cells when the camera comes close
    texture.needsUpdate = true;
    const w = width * resolution, h = height * resolution;
    const plane = new Mesh(new PlaneGeometry(w, h), new MeshBasicMaterial({ map: texture, transparent: true, depthWrite: false, side: DoubleSide }));
    plane.rotation.x = -Math.PI / 2; // local +x along the grid's columns, local +y along its rows
    const c = Math.cos(origin.yaw), s = Math.sin(origin.yaw);
    const centre = { x: origin.x + c * (w / 2) - s * (h / 2), y: origin.y + s * (w / 2) + c * (h / 2), z: 0 };
    const at = unityToThree(mapToTarget(centre, mft));
    const u = unityToThree(mapToTarget({ x: centre.x + c, y: centre.y + s, z: 0 }, mft));
    const g = new Group();
    g.position.set(at.x, -0.003, at.z); // just under the floor grid, which stays readable over it
    g.rotation.y = Math.atan2(-(u.z - at.z), u.x - at.x); // turns local +x onto the grid's columns
    g.add(plane);
    g.renderOrder = -1;
    this.group.add(g);
    this.grids.set(robotId, { digest: info.digest, mesh: g });
  }

  /** The robot's plan as a line on the floor (an empty plan hides it). */
  showPath(robotId: string, path: RobotPath | null, mft: RosTransform): void {
    const key = JSON.stringify(path?.poses ?? []);
    const old = this.lines.get(robotId);
    if (old?.key === key) return;
    if (old) { this.paths.remove(old.line); old.line.geometry.dispose(); }
    const points = (path?.poses ?? []).map((p) => unityToThree(mapToTarget({ x: p.x, y: p.y, z: 0 }, mft)));
    const geometry = new BufferGeometry();
    geometry.setAttribute("position", new BufferAttribute(new Float32Array(points.flatMap((p) => [p.x, 0.02, p.z])), 3));
    const line = new Line(geometry, new LineBasicMaterial({ color: PATH, depthTest: false }));
    line.renderOrder = 5;
    this.paths.add(line);
    this.lines.set(robotId, { key, line });
  }

  pathPoints(robotId: string): number { return this.lines.get(robotId)?.line.geometry.getAttribute("position").count ?? 0; }
}

function disposeAll(o: Group): void {
  o.traverse((x) => {
    if (x instanceof Mesh) { x.geometry.dispose(); const m = x.material as MeshBasicMaterial; m.map?.dispose(); m.dispose(); }
  });
}
