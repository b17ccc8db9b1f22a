// The robot's map and planned path on the floor: an occupancy grid (nav_msgs/OccupancyGrid, map
// frame, ROS axes) laid through map ← target onto the target frame, and the plan as a line.

import { DataTexture, DoubleSide, NearestMipmapNearestFilter, SRGBColorSpace, Group, Line, LineBasicMaterial, BufferGeometry, BufferAttribute, Mesh, MeshBasicMaterial, NearestFilter, PlaneGeometry } from "three";
import type { RobotMapInfo, RobotPath } from "./api";
import { mapToTarget, unityToThree, type RosTransform } from "./frames";

// RGBA, drawn opaque (a blended floor-sized plane costs a software renderer most of a frame);
// unknown cells are left out (alpha 0 is below the material's alphaTest)
const FREE = [40, 47, 62, 255], OCCUPIED = [226, 96, 96, 255], UNKNOWN = [0, 0, 0, 0];
const PATH = 0xffd166;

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
    // one texel of one mip level per pixel: filtering (bilinear or trilinear) a floor-sized texture
    // is what a software renderer pays most for, and the mip levels keep a far map from shimmering
    texture.minFilter = NearestMipmapNearestFilter;
    texture.generateMipmaps = true;
    texture.colorSpace = SRGBColorSpace; // the colours above are sRGB, as a page's are
    texture.needsUpdate = true;
    const w = width * resolution, h = height * resolution;
    const plane = new Mesh(new PlaneGeometry(w, h), new MeshBasicMaterial({ map: texture, alphaTest: 0.1, depthWrite: false, side: DoubleSide }));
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
