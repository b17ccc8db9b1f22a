// The image-target frame drawn with three.js: floor grid, the marker, labels, beacons, the robot.
// Positions come from the API in Unity axes and go through frames.ts.

import {
  AmbientLight, BufferGeometry, CanvasTexture, ConeGeometry, DirectionalLight, Group, GridHelper, Line,
  LineBasicMaterial, Mesh, MeshStandardMaterial, PerspectiveCamera, Plane, PlaneGeometry, Raycaster,
  Scene as ThreeScene, Sprite, SpriteMaterial, Vector2, Vector3, WebGLRenderer, CylinderGeometry, MeshBasicMaterial,
  Quaternion, Object3D, RingGeometry, DoubleSide,
} from "three";
import type { Beacon, Label, Robot } from "./api";
import { unityQuatToThree, unityToThree, threeToUnity, type Vec3, type Quat } from "./frames";

const BEACON = 0x2f7df6, SELECTED = 0xffb020, CANDIDATE = 0x38d39f, ROBOT = 0xe5484d;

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
  return s;
}

/** An arrow on the floor pointing along the object's Unity forward (three.js -z). */
function arrow(color: number, opacity = 1): Group {
  const g = new Group();
  const m = new MeshStandardMaterial({ color, transparent: opacity < 1, opacity });
  const shaft = new Mesh(new CylinderGeometry(0.04, 0.04, 0.4, 12), m);
  shaft.rotation.x = Math.PI / 2; shaft.position.set(0, 0.06, -0.1);
  const head = new Mesh(new ConeGeometry(0.11, 0.2, 16), m);
  head.rotation.x = -Math.PI / 2; head.position.set(0, 0.06, -0.38);
  const base = new Mesh(new CylinderGeometry(0.16, 0.16, 0.03, 24), m);
  base.position.y = 0.015;
  g.add(shaft, head, base);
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
  private robots = new Map<string, { body: Group; trail: Vec3[]; line: Line; tag: Sprite; status: string }>();
  private candidate: Group;
  private selected: string | null = null;
  private floor = new Plane(new Vector3(0, 1, 0), 0);
  private pending = false;
  private ray = new Raycaster();

  constructor(readonly canvas: HTMLCanvasElement) {
    this.renderer = new WebGLRenderer({ canvas, antialias: true, alpha: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.camera = new PerspectiveCamera(55, 1, 0.05, 100);
    this.camera.position.set(0, 7.5, 6.5);
    this.camera.lookAt(0, 0, -0.5);
    this.scene.add(new AmbientLight(0xffffff, 0.8));
    const sun = new DirectionalLight(0xffffff, 1.2); sun.position.set(3, 8, 4); this.scene.add(sun);
    this.scene.add(this.target);
    const grid = new GridHelper(10, 20, 0x56607a, 0x2c3342); grid.name = "floor";
    this.target.add(grid);
    this.target.add(this.marker());
    this.candidate = arrow(CANDIDATE, 0.45); this.candidate.visible = false;
    this.target.add(this.candidate);
    this.resize();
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
        g.add(pin, tag);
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
      const name = b.label_id ? labelNames.get(b.label_id) ?? "?" : null;
      if (!g || this.beaconLabels.get(b.id) !== name) {
        if (g) this.target.remove(g);
        g = arrow(b.id === this.selected ? SELECTED : BEACON);
        g.userData.id = b.id;
        if (name) { const tag = textSprite(`→ ${name}`, "#cfe0ff"); tag.position.set(0, 0.35, 0); g.add(tag); }
        this.beacons.set(b.id, g); this.beaconLabels.set(b.id, name); this.target.add(g);
      }
      place(g, b.position, b.rotation);
    }
    this.paintSelection();
  }

  select(id: string | null): void { this.selected = id; this.paintSelection(); }

  private paintSelection(): void {
    this.invalidate();
    for (const [id, g] of this.beacons) {
      const color = id === this.selected ? SELECTED : BEACON;
      g.traverse((o) => { if (o instanceof Mesh) (o.material as MeshStandardMaterial).color?.setHex(color); });
    }
  }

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
        const line = new Line(new BufferGeometry(), new LineBasicMaterial({ color: ROBOT }));
        const tag = textSprite(r.robot_id, "#ffd6d6");
        tag.position.y = 0.55; body.add(tag);
        v = { body, trail: [], line, tag, status: "" };
        this.robots.set(r.robot_id, v);
        this.target.add(body, line);
      }
      place(v.body, r.pose.position, r.pose.rotation);
      const last = v.trail[v.trail.length - 1];
      const p = r.pose.position;
      if (!last || Math.hypot(last.x - p.x, last.z - p.z) > 0.02) {
        v.trail.push({ ...p });
        if (v.trail.length > 500) v.trail.shift();
        v.line.geometry.setFromPoints(v.trail.map((q) => { const t = unityToThree(q); return new Vector3(t.x, 0.01, t.z); }));
      }
      const status = r.navigation ? `${r.robot_id}: ${r.navigation.status}` : r.robot_id;
      if (status !== v.status) {
        v.body.remove(v.tag);
        v.tag = textSprite(status, "#ffd6d6"); v.tag.position.y = 0.55; v.body.add(v.tag);
        v.status = status;
      }
    }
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

  drawn(): { beacons: { id: string; position: Vec3; yaw: number }[] } {
    const out = [];
    for (const [id, g] of this.beacons) {
      const u = threeToUnity(g.position);
      const q = new Quaternion().copy(g.quaternion);
      const fwd = new Vector3(0, 0, -1).applyQuaternion(q); // Unity +z
      const yaw = (Math.atan2(fwd.x, -fwd.z) * 180) / Math.PI;
      out.push({ id, position: u, yaw });
    }
    return { beacons: out };
  }

  render(): void { this.renderer.render(this.scene, this.camera); }

  /** Draw once at the next animation frame: the page renders only when something changed. */
  invalidate(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; if (!this.renderer.xr.isPresenting) this.render(); });
  }
}
