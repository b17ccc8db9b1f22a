// The image-target frame drawn with three.js: floor grid, the marker, labels, beacons, the robot.
// Positions come from the API in Unity axes and go through frames.ts.

import {
  AmbientLight, BufferAttribute, BufferGeometry, CanvasTexture, ConeGeometry, DirectionalLight, Group, GridHelper, Line,
  LineBasicMaterial, Mesh, MeshStandardMaterial, PerspectiveCamera, Plane, PlaneGeometry, Raycaster,
  Scene as ThreeScene, Sprite, SpriteMaterial, Vector2, Vector3, WebGLRenderer, CylinderGeometry, MeshBasicMaterial,
  Quaternion, Object3D, RingGeometry, DoubleSide, LineDashedMaterial,
} from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { mergeGeometries } from "three/addons/utils/BufferGeometryUtils.js";
import type { Beacon, Label, Robot } from "./api";
import { RobotMapLayer } from "./robotmap";
import { unityQuatToThree, unityToThree, threeToUnity, type Vec3, type Quat } from "./frames";

const TRAIL_POINTS = 500; // the robot's last 500 positions (2 cm apart) stay drawn
const HOME = { position: new Vector3(0, 7.5, 6.5), target: new Vector3(0, 0, -0.5) }; // the default view
const RAISE_M = 0.3, RAISES = 12; // a tag that would overlap another climbs in these steps
const BEACON = 0x2f7df6, SELECTED = 0xffb020, CANDIDATE = 0x38d39f, ROBOT = 0xe5484d;
export const ROUTE_DRIVEN = ROBOT, ROUTE_PLANNED = SELECTED; // a route being driven; one being built

function textSprite(text: string, color = "#fff", bg = "rgba(20,24,32,0.85)"): Sprite {
  const c = document.createElement("canvas");
  const ctx = c.getContext("2d")!;
  ctx.font = "28px system-ui, sans-serif";
  const w = Math.ceil(ctx.measureText(text).width) + 24;
  c.width = w; c.height = 44;
  ctx.font = "28px system-ui, sans-serif";
  ctx.fillStyle = bg; ctx.fillRect(0, 0, w, 44);
  ctx.fillStyle = color; ctx.textBaseline = "middle"; ctx.fillText(text, 12, 23);
  const s = new Sprite(new SpriteMaterial({ map: new CanvasTexture(c), depthTest: false }));
  s.scale.set(w / 160, 44 / 160, 1);
  s.renderOrder = 10;
  s.userData.text = text;
  return s;
}

/** An arrow on the floor pointing along the object's Unity forward (three.js -z). */
/** Shaft, head and base in one geometry, made once: a beacon is one draw, and fifty share it. */
const ARROW = (() => {
  const shaft = new CylinderGeometry(0.04, 0.04, 0.4, 12).rotateX(Math.PI / 2).translate(0, 0.06, -0.1);
  const head = new ConeGeometry(0.11, 0.2, 16).rotateX(-Math.PI / 2).translate(0, 0.06, -0.38);
  const base = new CylinderGeometry(0.16, 0.16, 0.03, 24).translate(0, 0.015, 0);
  return mergeGeometries([shaft, head, base]);
})();

function arrow(color: number, opacity = 1): Group {
  const g = new Group();
  g.add(new Mesh(ARROW, new MeshStandardMaterial({ color, transparent: opacity < 1, opacity })));
  return g;
}

function place(o: Object3D, p: Vec3, q?: Quat): void {
  const t = unityToThree(p);
  o.position.set(t.x, t.y, t.z);
  if (q) { const r = unityQuatToThree(q); o.quaternion.set(r.x, r.y, r.z, r.w); }
}

export class SceneView {
  readonly scene = new ThreeScene();
  readonly camera: PerspectiveCamera;
  readonly renderer: WebGLRenderer;
  /** Everything in the target frame; in AR it is moved onto the calibrated marker. */
  readonly target = new Group();
  private labels = new Map<string, Group>();
  private beacons = new Map<string, Group>();
  private beaconLabels = new Map<string, string | null>();
  private robots = new Map<string, { body: Group; trail: Vec3[]; line: Line; tag: Sprite; leader: Line; status: string }>();
  private candidate: Group;
  private routes = new Map<string, Line>();
  private selected: string | null = null;
  private floor = new Plane(new Vector3(0, 1, 0), 0);
  private pending = false;
  private readonly fullRatio = Math.min(2, window.devicePixelRatio || 1);
  /** While the camera moves on a renderer too slow for 30 frames a second, frames are drawn at
   * half resolution; the view at rest is always drawn whole. */
  private moving = false;
  private lastFrame = 0;
  private slowFrames = 0;
  private ray = new Raycaster();
  private cursor: Mesh;
  private halo: Mesh;
  readonly controls: OrbitControls;
  /** The robots' maps and plans, under everything else on the floor. */
  readonly maps = new RobotMapLayer();
  /** Tags placed in screen space each frame so that none covers another or a beacon. */
  private tags: { sprite: Sprite; base: number; leader: Line }[] = [];

  constructor(readonly canvas: HTMLCanvasElement) {
    this.renderer = new WebGLRenderer({ canvas, antialias: true, alpha: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(this.fullRatio);
    this.camera = new PerspectiveCamera(55, 1, 0.05, 100);
    this.camera.position.copy(HOME.position);
    this.camera.lookAt(HOME.target);
    this.scene.add(new AmbientLight(0xffffff, 0.8));
    const sun = new DirectionalLight(0xffffff, 1.2); sun.position.set(3, 8, 4); this.scene.add(sun);
    this.scene.add(this.target);
    const grid = new GridHelper(10, 20, 0x56607a, 0x2c3342); grid.name = "floor";
    this.target.add(grid, this.maps.group, this.maps.paths);
    this.target.add(this.marker());
    this.candidate = arrow(CANDIDATE, 0.45); this.candidate.visible = false;
    this.target.add(this.candidate);
    this.cursor = new Mesh(new RingGeometry(0.06, 0.09, 32), new MeshBasicMaterial({ color: CANDIDATE, side: DoubleSide }));
    this.cursor.rotation.x = -Math.PI / 2; this.cursor.position.y = 0.005; this.cursor.visible = false;
    this.target.add(this.cursor);
    this.halo = new Mesh(new RingGeometry(0.26, 0.3, 40), new MeshBasicMaterial({ color: SELECTED, side: DoubleSide }));
    this.halo.rotation.x = -Math.PI / 2; this.halo.visible = false;
    this.target.add(this.halo);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.copy(HOME.target);
    this.controls.maxPolarAngle = Math.PI / 2 - 0.05; // never under the floor
    this.controls.minDistance = 1; this.controls.maxDistance = 40;
    this.controls.addEventListener("change", () => this.invalidate());
    this.controls.addEventListener("start", () => { this.moving = true; this.slowFrames = 0; });
    this.controls.addEventListener("end", () => { this.moving = false; this.invalidate(); });
    this.controls.update();
    this.resize();
  }

  /** Which layers are drawn: the robots' maps, their planned paths. */
  showLayers(map: boolean, path: boolean): void {
    this.maps.group.visible = map;
    this.maps.paths.visible = path;
    this.invalidate();
  }

  /** The view the page opens with. */
  resetView(): void { this.moveCamera(HOME.position, HOME.target); }

  /** Straight down on the room, north (Unity +z) up. */
  topView(): void {
    const t = this.controls.target.clone();
    this.moveCamera(new Vector3(t.x, Math.max(8, this.camera.position.distanceTo(t)), t.z + 0.001), t);
  }

  private moveCamera(position: Vector3, target: Vector3): void {
    this.camera.position.copy(position);
    this.controls.target.copy(target);
    this.controls.update();
    this.invalidate();
  }

  /** The floor cursor: where the pointer rests (mouse, touch or arrow keys). */
  showCursor(at: Vec3 | null): void {
    this.invalidate();
    this.cursor.visible = !!at;
    if (at) place(this.cursor, at);
  }

  /** Screen right and screen up laid on the floor, in target coordinates (Unity axes), unit length. */
  floorAxes(): { right: Vec3; forward: Vec3 } {
    const inv = this.target.matrixWorld.clone().invert();
    const dir = new Vector3(); this.camera.getWorldDirection(dir);
    const up = new Vector3(0, 1, 0).applyQuaternion(this.camera.quaternion);
    // looking straight down, "up" on the screen is the camera's up; otherwise where it looks
    const ahead = Math.abs(dir.y) > 0.99 ? up : dir;
    const f = ahead.clone().transformDirection(inv); f.y = 0; f.normalize();
    const u = threeToUnity({ x: f.x, y: 0, z: f.z });
    return { forward: u, right: { x: u.z, y: 0, z: -u.x } };
  }

  /** The beacon, label or robot drawn at canvas pixel (x, y), nearest first. */
  pick(px: number, py: number): { kind: "beacon" | "label" | "robot"; id: string } | null {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new Vector2(((px - rect.left) / rect.width) * 2 - 1, -((py - rect.top) / rect.height) * 2 + 1);
    this.ray.setFromCamera(ndc, this.camera);
    const groups: [Object3D, "beacon" | "label" | "robot", string][] = [
      ...[...this.beacons].map(([id, g]) => [g, "beacon", id] as [Object3D, "beacon", string]),
      ...[...this.labels].map(([id, g]) => [g, "label", id] as [Object3D, "label", string]),
      ...[...this.robots].map(([id, r]) => [r.body, "robot", id] as [Object3D, "robot", string]),
    ];
    // the objects themselves first; a name tag (drawn over everything) only where no object is hit
    for (const tags of [false, true]) {
      let best: { kind: "beacon" | "label" | "robot"; id: string; d: number } | null = null;
      for (const [g, kind, id] of groups) {
        // meshes, then tags; never a leader line (three.js tests lines within a whole metre of the ray)
        const hit = this.ray.intersectObject(g, true).find((h) => (tags ? h.object instanceof Sprite : h.object instanceof Mesh));
        if (hit && (!best || hit.distance < best.d)) best = { kind, id, d: hit.distance };
      }
      if (best) return { kind: best.kind, id: best.id };
    }
    return null;
  }

  private marker(): Group {
    // the printed image target at the origin: a square with an arrow toward Unity +z
    const g = new Group(); g.name = "marker";
    const sheet = new Mesh(new PlaneGeometry(0.3, 0.3), new MeshBasicMaterial({ color: 0xf2f2f2, side: DoubleSide }));
    sheet.rotation.x = -Math.PI / 2; sheet.position.y = 0.002;
    const ring = new Mesh(new RingGeometry(0.05, 0.07, 32), new MeshBasicMaterial({ color: 0x111111, side: DoubleSide }));
    ring.rotation.x = -Math.PI / 2; ring.position.y = 0.004;
    const tip = arrow(0x111111); tip.scale.set(0.5, 0.2, 0.5); tip.position.z = -0.05;
    g.add(sheet, ring, tip);
    return g;
  }

  resize(): void {
    this.invalidate();
    const w = this.canvas.clientWidth || 800, h = this.canvas.clientHeight || 600;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  setLabels(labels: Label[]): void {
    this.invalidate();
    const keep = new Set(labels.map((l) => l.id));
    for (const [id, g] of this.labels) if (!keep.has(id)) { this.target.remove(g); this.labels.delete(id); }
    for (const l of labels) {
      let g = this.labels.get(l.id);
      if (!g || g.userData.name !== l.name) {
        if (g) this.target.remove(g);
        g = new Group(); g.userData.name = l.name;
        const pin = new Mesh(new CylinderGeometry(0.01, 0.01, 1, 6), new MeshBasicMaterial({ color: 0x8a93a6 }));
        pin.position.y = -0.5;
        const tag = textSprite(l.name); tag.position.y = 0.15;
        g.add(pin, tag, this.leaderFor(tag, 0.15));
        this.labels.set(l.id, g); this.target.add(g);
      }
      place(g, l.position);
    }
  }

  setBeacons(beacons: Beacon[], labelNames: Map<string, string>): void {
    this.invalidate();
    const keep = new Set(beacons.map((b) => b.id));
    for (const [id, g] of this.beacons) if (!keep.has(id)) { this.target.remove(g); this.beacons.delete(id); }
    for (const b of beacons) {
      let g = this.beacons.get(b.id);
      const name = b.label_id ? labelNames.get(b.label_id) ?? "(deleted place)" : null;
      if (!g || this.beaconLabels.get(b.id) !== name) {
        if (g) this.target.remove(g);
        g = arrow(b.id === this.selected ? SELECTED : BEACON);
        g.userData.id = b.id;
        if (name) { const tag = textSprite(`→ ${name}`, "#cfe0ff"); tag.position.set(0, 0.35, 0); g.add(tag, this.leaderFor(tag, 0.35)); }
        this.beacons.set(b.id, g); this.beaconLabels.set(b.id, name); this.target.add(g);
      }
      place(g, b.position, b.rotation);
    }
    this.paintSelection();
  }

  select(id: string | null): void { this.selected = id; this.paintSelection(); }

  /** The inspected object drawn with a ring around it (null: none). */
  highlight(p: { kind: string; id: string } | null): void {
    this.invalidate();
    const o = !p ? undefined : p.kind === "beacon" ? this.beacons.get(p.id) : p.kind === "label" ? this.labels.get(p.id) : this.robots.get(p.id)?.body;
    this.halo.visible = !!o;
    if (o) this.halo.position.set(o.position.x, 0.006, o.position.z);
  }

  private paintSelection(): void {
    this.invalidate();
    for (const [id, g] of this.beacons) {
      const color = id === this.selected ? SELECTED : BEACON;
      g.traverse((o) => { if (o instanceof Mesh) (o.material as MeshStandardMaterial).color?.setHex(color); });
    }
  }

  get candidateShown(): boolean { return this.candidate.visible; }

  /** The semi-transparent beacon that follows the pointer (null hides it). */
  showCandidate(at: Vec3 | null, rotation?: Quat): void {
    this.invalidate();
    this.candidate.visible = !!at;
    if (at) place(this.candidate, at, rotation ?? { x: 0, y: 0, z: 0, w: 1 });
  }

  setRobots(robots: Robot[]): void {
    this.invalidate();
    for (const r of robots) {
      let v = this.robots.get(r.robot_id);
      if (!v) {
        const body = new Group();
        const hull = new Mesh(new CylinderGeometry(0.18, 0.18, 0.2, 24), new MeshStandardMaterial({ color: ROBOT }));
        hull.position.y = 0.1;
        const nose = new Mesh(new ConeGeometry(0.07, 0.2, 12), new MeshStandardMaterial({ color: 0xffffff }));
        nose.rotation.x = -Math.PI / 2; nose.position.set(0, 0.22, -0.15);
        body.add(hull, nose);
        // a fixed buffer drawn up to the points so far: setFromPoints cannot grow a drawn line's buffer
        const geometry = new BufferGeometry();
        geometry.setAttribute("position", new BufferAttribute(new Float32Array(TRAIL_POINTS * 3), 3));
        geometry.setDrawRange(0, 0);
        const line = new Line(geometry, new LineBasicMaterial({ color: ROBOT }));
        line.frustumCulled = false; // its bounding sphere would be the empty buffer's
        const tag = textSprite(r.robot_id, "#ffd6d6");
        tag.position.y = 0.55;
        const leader = this.leaderFor(tag, 0.55);
        body.add(tag, leader);
        v = { body, trail: [], line, tag, leader, status: "" };
        this.robots.set(r.robot_id, v);
        this.target.add(body, line);
      }
      place(v.body, r.pose.position, r.pose.rotation);
      const last = v.trail[v.trail.length - 1];
      const p = r.pose.position;
      if (!last || Math.hypot(last.x - p.x, last.z - p.z) > 0.02) {
        v.trail.push({ ...p });
        if (v.trail.length > TRAIL_POINTS) v.trail.shift();
        const buffer = v.line.geometry.getAttribute("position") as BufferAttribute;
        v.trail.forEach((q, i) => { const t = unityToThree(q); buffer.setXYZ(i, t.x, 0.01, t.z); });
        buffer.needsUpdate = true;
        v.line.geometry.setDrawRange(0, v.trail.length);
      }
      const status = r.navigation ? `${r.robot_id}: ${r.navigation.status}` : r.robot_id;
      if (status !== v.status) {
        v.body.remove(v.tag);
        v.body.remove(v.leader);
        v.tag = textSprite(status, "#ffd6d6"); v.tag.position.y = 0.55;
        v.leader = this.leaderFor(v.tag, 0.55);
        v.body.add(v.tag, v.leader);
        v.status = status;
      }
    }
  }

  /** A route's stops joined by a dashed line on the floor, under ``key``; fewer than two points removes it. */
  showRoute(key: string, stops: Vec3[], color: number): void {
    this.invalidate();
    const old = this.routes.get(key);
    if (old) { this.target.remove(old); old.geometry.dispose(); (old.material as LineDashedMaterial).dispose(); this.routes.delete(key); }
    if (stops.length < 2) return;
    const geometry = new BufferGeometry().setFromPoints(stops.map((q) => { const t = unityToThree(q); return new Vector3(t.x, 0.02, t.z); }));
    const line = new Line(geometry, new LineDashedMaterial({ color, dashSize: 0.12, gapSize: 0.08 }));
    line.computeLineDistances(); // dashes are measured along the line
    line.userData.stops = stops.length;
    this.routes.set(key, line);
    this.target.add(line);
  }

  /** Where a ray through the canvas pixel (x, y) meets the floor, in target coordinates (Unity axes). */
  floorAt(px: number, py: number): Vec3 | null {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new Vector2(((px - rect.left) / rect.width) * 2 - 1, -((py - rect.top) / rect.height) * 2 + 1);
    this.ray.setFromCamera(ndc, this.camera);
    return this.rayToFloor(this.ray.ray.origin, this.ray.ray.direction);
  }

  /** A ray in world (three.js) coordinates against the target's floor plane (y = 0, no colliders). */
  rayToFloor(origin: Vector3, direction: Vector3): Vec3 | null {
    const inv = this.target.matrixWorld.clone().invert();
    const o = origin.clone().applyMatrix4(inv);
    const d = direction.clone().transformDirection(inv);
    const hit = new Vector3();
    this.ray.ray.origin.copy(o); this.ray.ray.direction.copy(d);
    if (!this.ray.ray.intersectPlane(this.floor, hit)) return null;
    if (o.distanceTo(hit) > 30) return null;
    const u = threeToUnity({ x: hit.x, y: 0, z: hit.z });
    return { x: u.x, y: 0, z: u.z };
  }

  /** The canvas pixel a target-frame point (Unity axes) is drawn at (tests move the mouse there). */
  project(p: Vec3): { x: number; y: number } {
    const t = unityToThree(p);
    const v = new Vector3(t.x, t.y, t.z).applyMatrix4(this.target.matrixWorld).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  /** The target frame laid on the real floor (AR): origin and yaw in the XR space. */
  placeTarget(origin: Vec3, yaw: number): void {
    this.invalidate();
    // over passthrough the real floor is there to see: the grid would only hide it
    const grid = this.target.getObjectByName("floor");
    if (grid) grid.visible = !this.renderer.xr.isPresenting;
    this.target.position.set(origin.x, origin.y, origin.z);
    this.target.quaternion.setFromAxisAngle(new Vector3(0, 1, 0), yaw);
    this.target.updateMatrixWorld(true);
  }

  drawn(): {
    beacons: { id: string; position: Vec3; yaw: number }[]; trails: Record<string, number>;
    layers: { map: boolean; path: boolean }; routes: Record<string, number>;
  } {
    const out = [];
    for (const [id, g] of this.beacons) {
      const u = threeToUnity(g.position);
      const q = new Quaternion().copy(g.quaternion);
      const fwd = new Vector3(0, 0, -1).applyQuaternion(q); // Unity +z
      const yaw = (Math.atan2(fwd.x, -fwd.z) * 180) / Math.PI;
      out.push({ id, position: u, yaw });
    }
    const trails: Record<string, number> = {};
    for (const [id, r] of this.robots) trails[id] = r.line.geometry.drawRange.count;
    const routes: Record<string, number> = {};
    for (const [key, line] of this.routes) routes[key] = line.userData.stops as number;
    return { beacons: out, trails, layers: { map: this.maps.group.visible, path: this.maps.paths.visible }, routes };
  }

  /** A thin line from where a tag belongs to where the declutter pass put it. */
  private leaderFor(sprite: Sprite, base: number): Line {
    const geometry = new BufferGeometry();
    geometry.setAttribute("position", new BufferAttribute(new Float32Array(6), 3));
    const leader = new Line(geometry, new LineBasicMaterial({ color: 0x8a93a6, depthTest: false }));
    leader.visible = false;
    this.tags.push({ sprite, base, leader });
    return leader;
  }

  /**
   * Greedy screen-space placement: nearest tags first keep their place; a tag that would cover
   * one already placed, or a beacon's arrow, climbs until it is free, joined to its place by a leader.
   */
  private declutter(): void {
    this.tags = this.tags.filter((t) => t.sprite.parent && this.inScene(t.sprite));
    const w = this.canvas.clientWidth || 800;
    const rectOf = (o: Object3D, halfW: number, halfH: number) => this.screenRect(o, halfW, halfH);
    // the beacons' arrows and the printed marker stay uncovered
    const marker = this.target.getObjectByName("marker");
    const taken = [...this.beacons.values(), ...(marker ? [marker] : [])].map((g) => rectOf(g, 0.2, 0.2));
    const overlaps = (a: { x0: number; x1: number; y0: number; y1: number }) =>
      taken.some((b) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1);
    const order = this.tags.map((t) => { t.sprite.position.set(0, t.base, 0); t.sprite.updateMatrixWorld(); return { t, r: rectOf(t.sprite, t.sprite.scale.x / 2, t.sprite.scale.y / 2) }; })
      .sort((a, b) => a.r.d - b.r.d);
    const margin = 4; // px kept from the canvas edges
    const screenUp = new Vector3(0, 1, 0).applyQuaternion(this.camera.quaternion);
    for (const { t, r: first } of order) {
      let r = first;
      // a tag past the canvas edge slides along the screen's horizontal until it reads whole
      const slide = r.x0 < margin ? margin - r.x0 : r.x1 > w - margin ? w - margin - r.x1 : 0;
      if (slide) {
        const right = new Vector3(1, 0, 0).applyQuaternion(this.camera.quaternion).multiplyScalar(slide * this.metresPerPx(r.d));
        const at = t.sprite.getWorldPosition(new Vector3()).add(right);
        t.sprite.position.copy(t.sprite.parent!.worldToLocal(at));
        t.sprite.updateMatrixWorld();
        r = rectOf(t.sprite, t.sprite.scale.x / 2, t.sprite.scale.y / 2);
      }
      // climb along the screen's up, which is the world's up only when the camera is level:
      // from the top view a tag raised toward the camera would only grow where it stands
      const start = t.sprite.getWorldPosition(new Vector3());
      for (let k = 1; k <= RAISES && overlaps(r); k++) {
        t.sprite.position.copy(t.sprite.parent!.worldToLocal(start.clone().addScaledVector(screenUp, k * RAISE_M)));
        t.sprite.updateMatrixWorld();
        r = rectOf(t.sprite, t.sprite.scale.x / 2, t.sprite.scale.y / 2);
      }
      taken.push(r);
      const moved = t.sprite.position.y - t.base > 1e-6 || Math.abs(t.sprite.position.x) + Math.abs(t.sprite.position.z) > 1e-6;
      t.leader.visible = moved;
      if (moved) {
        const a = t.leader.geometry.getAttribute("position") as BufferAttribute;
        const p = t.sprite.position;
        a.setXYZ(0, 0, t.base - 0.1, 0); a.setXYZ(1, p.x, p.y - t.sprite.scale.y / 2, p.z);
        a.needsUpdate = true;
        t.leader.geometry.computeBoundingSphere();
      }
    }
  }

  private inScene(o: Object3D): boolean {
    for (let p: Object3D | null = o; p; p = p.parent) if (p === this.scene) return true;
    return false;
  }

  /** Where each tag ended up on the screen (tests check that none overlaps another). */
  tagRects(): { text: string; x0: number; x1: number; y0: number; y1: number }[] {
    return this.tags.map((t) => {
      const { x0, x1, y0, y1 } = this.screenRect(t.sprite, t.sprite.scale.x / 2, t.sprite.scale.y / 2);
      return { text: String(t.sprite.userData.text ?? ""), x0, x1, y0, y1 };
    });
  }

  /** Metres per canvas pixel at distance ``d`` from the camera. */
  private metresPerPx(d: number): number {
    return (2 * d * Math.tan((this.camera.fov * Math.PI) / 360)) / (this.canvas.clientHeight || 600);
  }

  /** The canvas-pixel box of a camera-facing rectangle (half sizes in metres) at ``o``, and its distance. */
  private screenRect(o: Object3D, halfW: number, halfH: number): { x0: number; x1: number; y0: number; y1: number; d: number } {
    const p = o.getWorldPosition(new Vector3());
    const d = p.distanceTo(this.camera.position);
    const v = p.clone().project(this.camera);
    const x = ((v.x + 1) / 2) * (this.canvas.clientWidth || 800), y = ((1 - v.y) / 2) * (this.canvas.clientHeight || 600);
    const k = this.metresPerPx(d);
    return { x0: x - halfW / k, x1: x + halfW / k, y0: y - halfH / k, y1: y + halfH / k, d };
  }

  render(): void {
    if (!this.renderer.xr.isPresenting) { this.scene.updateMatrixWorld(); this.declutter(); }
    this.renderer.render(this.scene, this.camera);
  }

  /** Draw once at the next animation frame: the page renders only when something changed. */
  invalidate(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame((now) => {
      this.pending = false;
      if (this.renderer.xr.isPresenting) return;
      // consecutive frames of a drag that came later than 30 fps would: the renderer cannot keep up
      this.slowFrames = this.moving && now - this.lastFrame > 34 ? this.slowFrames + 1 : this.moving ? Math.max(0, this.slowFrames - 1) : 0;
      this.lastFrame = now;
      const ratio = this.moving && this.slowFrames >= 3 ? this.fullRatio / 2 : this.fullRatio;
      if (this.renderer.getPixelRatio() !== ratio) {
        this.renderer.setPixelRatio(ratio);
        this.renderer.setSize(this.canvas.clientWidth || 800, this.canvas.clientHeight || 600, false);
      }
      this.render();
    });
  }
}
