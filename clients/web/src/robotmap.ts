// The robot's map and planned path on the floor: an occupancy grid (nav_msgs/OccupancyGrid, map
// frame, ROS axes) laid through map ← target onto the target frame, and the plan as a line.

import {
  DoubleSide,
  Group,
  Line,
  LineBasicMaterial,
  BufferGeometry,
  BufferAttribute,
  Mesh,
  MeshBasicMaterial,
} from "three";
import type { RobotMapInfo, RobotPath } from "./api";
import { mapToTarget, unityToThree, type RosTransform } from "./frames";

// drawn opaque, flat colours (sRGB, as a page's are); unknown cells are left out
const FREE = 0x282f3e,
  OCCUPIED = 0xe26060;
const PATH = 0xffd166;
const LETHAL = 65; // Nav2's lethal reading: a cell at or past it is an obstacle

/** The cells of a reported map: base64 → zlib inflate (the browser's own) → int8, row 0 at the origin. */
export async function decodeCells(data: string): Promise<Int8Array> {
  const packed = Uint8Array.from(atob(data), (c) => c.charCodeAt(0));
  const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Int8Array(await new Response(stream).arrayBuffer());
}

/** A cell's kind: −1 unknown, 0 free, 1 occupied. */
const kindOf = (v: number) => (v < 0 ? -1 : v >= LETHAL ? 1 : 0);

/** A block of cells of one kind: columns col … col + cols − 1, rows row … row + rows − 1. */
export interface CellBlock {
  col: number;
  row: number;
  cols: number;
  rows: number;
  occupied: boolean;
}

/**
 * The known cells of a ``width``-column grid as few rectangles: runs of one kind along each row,
 * a run stacked onto the one below where both span the same columns. Every known cell lies in
 * exactly one block; unknown cells (negative) in none.
 */
export function blocks(cells: Int8Array, width: number): CellBlock[] {
  const out: CellBlock[] = [];
  let below = new Map<number, CellBlock>(); // the previous row's runs, by (first column, length, kind)
  for (let row = 0; row * width < cells.length; row++) {
    const here = new Map<number, CellBlock>();
    for (let col = 0; col < width;) {
      const kind = kindOf(cells[row * width + col]);
      let end = col + 1;
      while (end < width && kindOf(cells[row * width + end]) === kind) end++;
      if (kind >= 0) {
        const key = (col * (width + 1) + end) * 2 + kind;
        let block = below.get(key);
        if (block) block.rows++;
        else out.push((block = { col, row, cols: end - col, rows: 1, occupied: kind === 1 }));
        here.set(key, block);
      }
      col = end;
    }
    below = here;
  }
  return out;
}

/** The blocks of one kind as two triangles each, in a plane centred on the grid (x along columns, y along rows). */
function blockGeometry(
  all: CellBlock[],
  occupied: boolean,
  width: number,
  height: number,
  resolution: number,
): BufferGeometry {
  const mine = all.filter((b) => b.occupied === occupied);
  const xy = new Float32Array(mine.length * 12);
  const index = mine.length * 4 > 65535 ? new Uint32Array(mine.length * 6) : new Uint16Array(mine.length * 6);
  const x0 = (width * resolution) / 2,
    y0 = (height * resolution) / 2;
  mine.forEach((b, i) => {
    const l = b.col * resolution - x0,
      r = (b.col + b.cols) * resolution - x0;
    const bottom = b.row * resolution - y0,
      top = (b.row + b.rows) * resolution - y0;
    xy.set([l, bottom, 0, r, bottom, 0, r, top, 0, l, top, 0], i * 12);
    index.set(
      [0, 1, 2, 0, 2, 3].map((k) => k + i * 4),
      i * 6,
    );
  });
  const geometry = new BufferGeometry();
  geometry.setAttribute("position", new BufferAttribute(xy, 3));
  geometry.setIndex(new BufferAttribute(index, 1));
  return geometry;
}

export class RobotMapLayer {
  readonly group = new Group();
  readonly paths = new Group();
  private grids = new Map<string, { digest: string; mesh: Group }>();
  private lines = new Map<string, { key: string; line: Line }>();

  constructor() {
    this.group.name = "robot maps";
    this.paths.name = "robot paths";
  }

  digest(robotId: string): string | null {
    return this.grids.get(robotId)?.digest ?? null;
  }

  /** Lay ``cells`` (``info``'s grid) on the floor, replacing the robot's previous map. */
  showMap(robotId: string, info: RobotMapInfo, cells: Int8Array): void {
    const old = this.grids.get(robotId);
    if (old) {
      this.group.remove(old.mesh);
      disposeAll(old.mesh);
    }
    const { width, height, resolution, origin, map_from_target: mft } = info;
    const w = width * resolution,
      h = height * resolution;
    // merged blocks, not a texture: sampling a floor-sized texture is what a software renderer
    // paid most for each frame (with the map shown a drag's frames took 25 ms of GPU process, 10 without)
    const found = blocks(cells, width);
    const plane = new Group();
    for (const occupied of [false, true]) {
      const material = new MeshBasicMaterial({
        color: occupied ? OCCUPIED : FREE,
        depthWrite: false,
        side: DoubleSide,
      });
      const mesh = new Mesh(blockGeometry(found, occupied, width, height, resolution), material);
      plane.add(mesh);
    }
    plane.rotation.x = -Math.PI / 2; // local +x along the grid's columns, local +y along its rows
    const c = Math.cos(origin.yaw),
      s = Math.sin(origin.yaw);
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
    if (old) {
      this.paths.remove(old.line);
      old.line.geometry.dispose();
    }
    const points = (path?.poses ?? []).map((p) => unityToThree(mapToTarget({ x: p.x, y: p.y, z: 0 }, mft)));
    const geometry = new BufferGeometry();
    geometry.setAttribute(
      "position",
      new BufferAttribute(new Float32Array(points.flatMap((p) => [p.x, 0.02, p.z])), 3),
    );
    const line = new Line(geometry, new LineBasicMaterial({ color: PATH, depthTest: false }));
    line.renderOrder = 5;
    this.paths.add(line);
    this.lines.set(robotId, { key, line });
  }

  pathPoints(robotId: string): number {
    return this.lines.get(robotId)?.line.geometry.getAttribute("position").count ?? 0;
  }
}

function disposeAll(o: Group): void {
  o.traverse((x) => {
    if (x instanceof Mesh) {
      x.geometry.dispose();
      (x.material as MeshBasicMaterial).dispose();
    }
  });
}
