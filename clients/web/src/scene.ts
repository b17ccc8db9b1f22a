// The image-target frame drawn with three.js: floor grid, the marker, labels, beacons, the robot.
// Positions come from the API in Unity axes and go through frames.ts.

import {
  BufferAttribute,
  BufferGeometry,
  CanvasTexture,
  ConeGeometry,
  Group,
  GridHelper,
  Line,
  LineBasicMaterial,
  Mesh,
  PerspectiveCamera,
  Plane,
  PlaneGeometry,
  Raycaster,
  Scene as ThreeScene,
  Sprite,
  SpriteMaterial,
  Vector2,
  Vector3,
  WebGLRenderer,
  CylinderGeometry,
  MeshBasicMaterial,
  Quaternion,
  Object3D,
  RingGeometry,
  LineDashedMaterial,
} from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { mergeGeometries } from "three/addons/utils/BufferGeometryUtils.js";
import type { Beacon, Label, Robot } from "./api";
import { RobotMapLayer } from "./robotmap";
import { Instances } from "./instances";
import { TAG_BACKGROUND, TagLayer, canvas2d, type Rect, type TagItem } from "./tags";
import type { Picked } from "./inspector";
import { conditionText } from "./robotstatus";
import { unityQuatToThree, unityToThree, threeToUnity, type Vec3, type Quat } from "./frames";

/** ``?frame-timing`` in the page's address: each frame's own work is measured (User Timing), for
 * bench/web_client.py; off, nothing is kept (a measure a frame would grow without end). */
const FRAME_TIMING = typeof location !== "undefined" && new URLSearchParams(location.search).has("frame-timing");

const TRAIL_POINTS = 500; // the robot's last 500 positions (2 cm apart) stay drawn
const HOME = { position: new Vector3(0, 7.5, 6.5), target: new Vector3(0, 0, -0.5) }; // the default view
// UNREACHABLE: a beacon some robot's own map rules out (a Go sending that robot there is refused)
const UNREACHABLE = 0x6b7280;
const PAGE = 0x12151c,
  BEACON = 0x2f7df6,
  SELECTED = 0xffb020,
  CANDIDATE = 0x38d39f,
  ROBOT = 0xe5484d,
  PIN = 0x8a93a6;
export const ROUTE_DRIVEN = ROBOT,
  ROUTE_PLANNED = SELECTED; // a route being driven; one being built

/** A name in the scene itself, for AR (where no page is drawn over the view); on the page the tag layer draws it. */
function textSprite(text: string, color = "#fff", bg = TAG_BACKGROUND): Sprite {
  const c = document.createElement("canvas");
  const ctx = canvas2d(c);
  ctx.font = "28px system-ui, sans-serif";
  const w = Math.ceil(ctx.measureText(text).width) + 24;
  c.width = w;
  c.height = 44;
  ctx.font = "28px system-ui, sans-serif";
  ctx.fillStyle = bg;
  ctx.fillRect(0, 0, w, 44);
  ctx.fillStyle = color;
  ctx.textBaseline = "middle";
  ctx.fillText(text, 12, 23);
  const s = new Sprite(new SpriteMaterial({ map: new CanvasTexture(c), depthTest: false }));
  s.scale.set(w / 160, 44 / 160, 1);
  s.renderOrder = 10;
  return s;
}

/**
 * Light and shade painted into the vertices once (a light from above, in front and to the side):
 * the scene is drawn without lights. A lit material costs a software renderer twice the frame
 * time of an unlit one; the solids still read as solids.
 */
function shaded<G extends BufferGeometry>(geometry: G): G {
  const n = geometry.getAttribute("normal");
  const light = new Vector3(0.4, 1, 0.5).normalize(),
    v = new Vector3();
  const colors = new Float32Array(n.count * 3);
  for (let i = 0; i < n.count; i++)
    colors.fill(0.55 + 0.45 * Math.max(0, v.fromBufferAttribute(n, i).dot(light)), 3 * i, 3 * i + 3);
  geometry.setAttribute("color", new BufferAttribute(colors, 3));
  return withoutNormals(geometry);
}

/** An unlit material never reads normals, but their presence is another shader to compile: the
 * solids then share the floor grid's (each costs the first frame ≈ 80 ms on a software renderer). */
function withoutNormals<G extends BufferGeometry>(geometry: G): G {
  geometry.deleteAttribute("normal");
  return geometry;
}

/** One colour painted into the vertices, white (the material's colour shows as it is): flat shapes
 * then share the solids' shader. */
function flat<G extends BufferGeometry>(geometry: G): G {
  geometry.setAttribute(
    "color",
    new BufferAttribute(new Float32Array(geometry.getAttribute("position").count * 3).fill(1), 3),
  );
  return withoutNormals(geometry);
}

/** A solid of ``color``, shaded as its vertices say (``shaded`` or ``flat``); seen from above only. */
const solid = (color: number, opacity = 1) =>
  new MeshBasicMaterial({ color, vertexColors: true, transparent: opacity < 1, opacity });

/** An arrow on the floor pointing along the object's Unity forward (three.js -z). */
/** Shaft, head and base in one geometry, made once: a beacon is one draw, and fifty share it. */
const ARROW = (() => {
  const shaft = new CylinderGeometry(0.04, 0.04, 0.4, 12).rotateX(Math.PI / 2).translate(0, 0.06, -0.1);
  const head = new ConeGeometry(0.11, 0.2, 16).rotateX(-Math.PI / 2).translate(0, 0.06, -0.38);
  const base = new CylinderGeometry(0.16, 0.16, 0.03, 24).translate(0, 0.015, 0);
  return shaded(mergeGeometries([shaft, head, base]));
})();
/** A place's pin, hanging from its tag to the floor. */
const PIN_GEOMETRY = shaded(new CylinderGeometry(0.01, 0.01, 1, 6).translate(0, -0.5, 0));
/** What beacons and places are picked by: never drawn (Instances draws them), still hit by rays. */
const UNDRAWN = new MeshBasicMaterial();
function undrawn(geometry: BufferGeometry): Mesh {
  const m = new Mesh(geometry, UNDRAWN);
  m.visible = false;
  return m;
}

function arrow(color: number, opacity = 1): Group {
  const g = new Group();
  g.add(new Mesh(ARROW, solid(color, opacity)));
  return g;
}

/** A rasteriser without a GPU behind it (Chromium's SwiftShader, Mesa's llvmpipe, Windows' WARP). */
const SOFTWARE = /swiftshader|llvmpipe|softpipe|software|warp/i;

/** What draws: the GPU (or software rasteriser) as the browser names it. */
function rendererName(gl: WebGLRenderingContext | WebGL2RenderingContext): string {
  const info = gl.getExtension("WEBGL_debug_renderer_info");
  return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
}

/**
 * The scene's renderer: antialiased on a GPU; on a software rasteriser not, where multisampling
 * costs about a third of every frame. Which it is shows only once a context exists, and a canvas
 * keeps its first context's settings, so on a GPU the canvas is swapped for a fresh one.
 */
function makeRenderer(canvas: HTMLCanvasElement): WebGLRenderer {
  // opaque: the canvas fills the page, and a blended full-screen layer costs a software compositor dear
  const options = { alpha: false, preserveDrawingBuffer: true };
  const plain = new WebGLRenderer({ canvas, antialias: false, ...options });
  if (SOFTWARE.test(rendererName(plain.getContext()))) return plain;
  plain.dispose();
  plain.forceContextLoss();
  const fresh = canvas.cloneNode() as HTMLCanvasElement; // id, label, tabindex and role go with it
  canvas.replaceWith(fresh);
  return new WebGLRenderer({ canvas: fresh, antialias: true, ...options });
}

function place(o: Object3D, p: Vec3, q?: Quat): void {
  const t = unityToThree(p);
  o.position.set(t.x, t.y, t.z);
  if (q) {
    const r = unityQuatToThree(q);
    o.quaternion.set(r.x, r.y, r.z, r.w);
  }
}

/** A name in the scene: what it names, where (``base`` above ``anchor``), and its AR sprite once made. */
interface Tag {
  anchor: Object3D;
  base: number;
  text: string;
  color: string;
  owner: Picked;
  sprite: Sprite | null;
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
  private unreachable = new Set<string>(); // beacons some robot's map rules out, drawn greyed
  private robots = new Map<
    string,
    { body: Group; trail: Vec3[]; line: Line; tag: Tag; status: string; footprint: Mesh | null; radius: number }
  >();
  private candidate: Group;
  private asked: Group[] = []; // an asked answer's beacons, until it is answered
  private routes = new Map<string, Line>();
  private selected: string | null = null;
  private floor = new Plane(new Vector3(0, 1, 0), 0);
  private pending = false;
  private shown = false;
  private readonly fullRatio = Math.min(2, window.devicePixelRatio || 1);
  /** While the camera moves on a renderer too slow for 30 frames a second, frames are drawn at
   * half resolution; the view at rest is always drawn whole. */
  private moving = false;
  private lastFrame = 0;
  private slowFrames = 0;
  /** A drag was seen too slow for 30 frames a second: later drags start at half resolution. */
  private slowRenderer = false;
  private ray = new Raycaster();
  private cursor: Mesh;
  private halo: Mesh;
  readonly controls: OrbitControls;
  /** The robots' maps and plans, under everything else on the floor. */
  readonly maps = new RobotMapLayer();
  /** Every name: on the page a tag placed in screen space each frame; in AR a sprite, made when first needed. */
  private tags: Tag[] = [];
  private readonly tagLayer: TagLayer<Picked>;
  private tagsShown = true;
  private beaconDraw: Instances;
  private pinDraw: Instances;

  readonly canvas: HTMLCanvasElement;

  constructor(given: HTMLCanvasElement) {
    this.renderer = makeRenderer(given);
    this.canvas = this.renderer.domElement;
    this.renderer.setClearColor(PAGE); // the page's own background (style.css), which the canvas covers
    this.renderer.setPixelRatio(this.fullRatio);
    this.renderer.info.autoReset = false;
    this.camera = new PerspectiveCamera(55, 1, 0.05, 100);
    this.camera.position.copy(HOME.position);
    this.camera.lookAt(HOME.target);
    this.scene.add(this.target);
    const grid = new GridHelper(10, 20, 0x56607a, 0x2c3342);
    grid.name = "floor";
    this.target.add(grid, this.maps.group, this.maps.paths);
    this.target.add(this.marker());
    this.candidate = arrow(CANDIDATE, 0.45);
    this.candidate.visible = false;
    this.target.add(this.candidate);
    this.cursor = new Mesh(flat(new RingGeometry(0.06, 0.09, 32)), solid(CANDIDATE));
    this.cursor.rotation.x = -Math.PI / 2;
    this.cursor.position.y = 0.005;
    this.cursor.visible = false;
    this.target.add(this.cursor);
    this.halo = new Mesh(flat(new RingGeometry(0.26, 0.3, 40)), solid(SELECTED));
    this.halo.rotation.x = -Math.PI / 2;
    this.halo.visible = false;
    this.target.add(this.halo);
    this.beaconDraw = new Instances(ARROW, solid(0xffffff), this.target);
    this.pinDraw = new Instances(PIN_GEOMETRY, solid(0xffffff), this.target);
    this.tagLayer = new TagLayer(this.fullRatio);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.copy(HOME.target);
    this.controls.maxPolarAngle = Math.PI / 2 - 0.05; // never under the floor
    this.controls.minDistance = 1;
    this.controls.maxDistance = 40;
    this.controls.addEventListener("change", () => this.invalidate());
    this.controls.addEventListener("start", () => {
      this.moving = true;
      this.slowFrames = 0;
      this.lastFrame = 0;
    });
    this.controls.addEventListener("end", () => {
      this.moving = false;
      this.invalidate();
    });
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
  resetView(): void {
    this.moveCamera(HOME.position, HOME.target);
  }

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
    const dir = new Vector3();
    this.camera.getWorldDirection(dir);
    const up = new Vector3(0, 1, 0).applyQuaternion(this.camera.quaternion);
    // looking straight down, "up" on the screen is the camera's up; otherwise where it looks
    const ahead = Math.abs(dir.y) > 0.99 ? up : dir;
    const f = ahead.clone().transformDirection(inv);
    f.y = 0;
    f.normalize();
    const u = threeToUnity({ x: f.x, y: 0, z: f.z });
    return { forward: u, right: { x: u.z, y: 0, z: -u.x } };
  }

  /** The beacon, label or robot drawn at canvas pixel (x, y), nearest first. */
  pick(px: number, py: number): Picked | null {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new Vector2(((px - rect.left) / rect.width) * 2 - 1, -((py - rect.top) / rect.height) * 2 + 1);
    this.ray.setFromCamera(ndc, this.camera);
    const groups: [Object3D, "beacon" | "label" | "robot", string][] = [
      ...[...this.beacons].map(([id, g]) => [g, "beacon", id] as [Object3D, "beacon", string]),
      ...[...this.labels].map(([id, g]) => [g, "label", id] as [Object3D, "label", string]),
      ...[...this.robots].map(([id, r]) => [r.body, "robot", id] as [Object3D, "robot", string]),
    ];
    // the objects themselves first; a name tag (drawn over everything) only where no object is hit
    let best: (Picked & { d: number }) | null = null;
    for (const [g, kind, id] of groups) {
      // meshes only: three.js tests lines within a whole metre of the ray
      const hit = this.ray.intersectObject(g, true).find((h) => h.object instanceof Mesh);
      if (hit && (!best || hit.distance < best.d)) best = { kind, id, d: hit.distance };
    }
    if (best) return { kind: best.kind, id: best.id };
    return this.tagLayer.at(px - rect.left, py - rect.top)?.item.owner ?? null;
  }

  private marker(): Group {
    // the printed image target at the origin: a square with an arrow toward Unity +z
    const g = new Group();
    g.name = "marker";
    const sheet = new Mesh(flat(new PlaneGeometry(0.3, 0.3)), solid(0xf2f2f2));
    sheet.rotation.x = -Math.PI / 2;
    sheet.position.y = 0.002;
    const ring = new Mesh(flat(new RingGeometry(0.05, 0.07, 32)), solid(0x111111));
    ring.rotation.x = -Math.PI / 2;
    ring.position.y = 0.004;
    const tip = arrow(0x111111);
    tip.scale.set(0.5, 0.2, 0.5);
    tip.position.z = -0.05;
    g.add(sheet, ring, tip);
    return g;
  }

  resize(): void {
    this.invalidate();
    const w = this.canvas.clientWidth || 800,
      h = this.canvas.clientHeight || 600;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  setLabels(labels: Label[]): void {
    this.invalidate();
    const keep = new Set(labels.map((l) => l.id));
    for (const [id, g] of this.labels)
      if (!keep.has(id)) {
        this.drop(g);
        this.labels.delete(id);
      }
    for (const l of labels) {
      let g = this.labels.get(l.id);
      if (!g || g.userData.name !== l.name) {
        if (g) this.drop(g);
        g = new Group();
        g.userData.name = l.name;
        g.add(undrawn(PIN_GEOMETRY));
        this.tagged(g, 0.15, l.name, "#fff", { kind: "label", id: l.id });
        this.labels.set(l.id, g);
        this.target.add(g);
      }
      place(g, l.position);
    }
  }

  setBeacons(beacons: Beacon[], labelNames: Map<string, string>): void {
    this.invalidate();
    const keep = new Set(beacons.map((b) => b.id));
    for (const [id, g] of this.beacons)
      if (!keep.has(id)) {
        this.drop(g);
        this.beacons.delete(id);
      }
    for (const b of beacons) {
      let g = this.beacons.get(b.id);
      const name = b.label_id ? (labelNames.get(b.label_id) ?? "(deleted place)") : null;
      if (!g || this.beaconLabels.get(b.id) !== name) {
        if (g) this.drop(g);
        g = new Group();
        g.add(undrawn(ARROW));
        g.userData.id = b.id;
        if (name) this.tagged(g, 0.35, `→ ${name}`, "#cfe0ff", { kind: "beacon", id: b.id });
        this.beacons.set(b.id, g);
        this.beaconLabels.set(b.id, name);
        this.target.add(g);
      }
      place(g, b.position, b.rotation);
    }
  }

  select(id: string | null): void {
    this.selected = id;
    this.invalidate();
  }

  /** The inspected object drawn with a ring around it (null: none). */
  highlight(p: { kind: string; id: string } | null): void {
    this.invalidate();
    const o = !p
      ? undefined
      : p.kind === "beacon"
        ? this.beacons.get(p.id)
        : p.kind === "label"
          ? this.labels.get(p.id)
          : this.robots.get(p.id)?.body;
    this.halo.visible = !!o;
    if (o) this.halo.position.set(o.position.x, 0.006, o.position.z);
  }

  get candidateShown(): boolean {
    return this.candidate.visible;
  }

  /** The semi-transparent beacon that follows the pointer (null hides it). */
  showCandidate(at: Vec3 | null, rotation?: Quat): void {
    this.invalidate();
    this.candidate.visible = !!at;
    if (at) place(this.candidate, at, rotation ?? { x: 0, y: 0, z: 0, w: 1 });
  }

  /** The beacons an asked answer would make, semi-transparent until it is answered (empty: none). */
  showAsked(poses: { position: Vec3; rotation: Quat }[]): void {
    this.invalidate();
    while (this.asked.length < poses.length) {
      const g = arrow(CANDIDATE, 0.45);
      this.target.add(g);
      this.asked.push(g);
    }
    this.asked.forEach((g, k) => {
      const p = poses[k];
      g.visible = !!p;
      if (p) place(g, p.position, p.rotation);
    });
  }

  get askedShown(): number {
    return this.asked.filter((g) => g.visible).length;
  }

  setRobots(robots: Robot[]): void {
    this.invalidate();
    this.unreachable = new Set(robots.flatMap((r) => r.unreachable.map((u) => u.beacon_id)));
    for (const r of robots) {
      let v = this.robots.get(r.robot_id);
      const pose = r.pose;
      if (!pose) {
        // not localised: nowhere to draw it (the fleet panel and the inspector say so)
        if (v) v.body.visible = false;
        continue;
      }
      if (!v) {
        const body = new Group();
        const hull = new Mesh(shaded(new CylinderGeometry(0.18, 0.18, 0.2, 24)), solid(ROBOT));
        hull.position.y = 0.1;
        const nose = new Mesh(shaded(new ConeGeometry(0.07, 0.2, 12)), solid(0xffffff));
        nose.rotation.x = -Math.PI / 2;
        nose.position.set(0, 0.22, -0.15);
        body.add(hull, nose);
        // a fixed buffer drawn up to the points so far: setFromPoints cannot grow a drawn line's buffer
        const geometry = new BufferGeometry();
        geometry.setAttribute("position", new BufferAttribute(new Float32Array(TRAIL_POINTS * 3), 3));
        geometry.setDrawRange(0, 0);
        const line = new Line(geometry, new LineBasicMaterial({ color: ROBOT }));
        line.frustumCulled = false; // its bounding sphere would be the empty buffer's
        const tag = this.tagged(body, 0.55, r.robot_id, "#ffd6d6", { kind: "robot", id: r.robot_id });
        v = { body, trail: [], line, tag, status: "", footprint: null, radius: 0 };
        this.robots.set(r.robot_id, v);
        this.target.add(body, line);
      }
      v.body.visible = true;
      place(v.body, pose.position, pose.rotation);
      // the footprint its daemon keeps from obstacles (a goal nearer one is refused): a ring on the floor
      const radius = r.map?.footprint_radius_m ?? 0;
      if (radius !== v.radius) {
        if (v.footprint) {
          v.body.remove(v.footprint);
          v.footprint.geometry.dispose();
          v.footprint = null;
        }
        if (radius > 0) {
          v.footprint = new Mesh(flat(new RingGeometry(Math.max(0, radius - 0.015), radius, 48)), solid(0xffd6d6)); // lighter than the hull it circles
          v.footprint.rotation.x = -Math.PI / 2;
          v.footprint.position.y = 0.006;
          v.footprint.name = "footprint";
          v.body.add(v.footprint);
        }
        v.radius = radius;
      }
      const last = v.trail[v.trail.length - 1];
      const p = pose.position;
      if (!last || Math.hypot(last.x - p.x, last.z - p.z) > 0.02) {
        v.trail.push({ ...p });
        if (v.trail.length > TRAIL_POINTS) v.trail.shift();
        const buffer = v.line.geometry.getAttribute("position") as BufferAttribute;
        v.trail.forEach((q, i) => {
          const t = unityToThree(q);
          buffer.setXYZ(i, t.x, 0.01, t.z);
        });
        buffer.needsUpdate = true;
        v.line.geometry.setDrawRange(0, v.trail.length);
      }
      const condition = conditionText(r);
      const status =
        (r.navigation ? `${r.robot_id}: ${r.navigation.status}` : r.robot_id) + (condition ? ` · ${condition}` : "");
      if (status !== v.status) {
        this.untag(v.tag);
        v.tag = this.tagged(v.body, 0.55, status, "#ffd6d6", { kind: "robot", id: r.robot_id });
        v.status = status;
      }
    }
  }

  /** A route's stops joined by a dashed line on the floor, under ``key``; fewer than two points removes it. */
  showRoute(key: string, stops: Vec3[], color: number): void {
    this.invalidate();
    const old = this.routes.get(key);
    if (old) {
      this.target.remove(old);
      old.geometry.dispose();
      (old.material as LineDashedMaterial).dispose();
      this.routes.delete(key);
    }
    if (stops.length < 2) return;
    const geometry = new BufferGeometry().setFromPoints(
      stops.map((q) => {
        const t = unityToThree(q);
        return new Vector3(t.x, 0.02, t.z);
      }),
    );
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
    this.ray.ray.origin.copy(o);
    this.ray.ray.direction.copy(d);
    if (!this.ray.ray.intersectPlane(this.floor, hit)) return null;
    if (o.distanceTo(hit) > 30) return null;
    const u = threeToUnity({ x: hit.x, y: 0, z: hit.z });
    return { x: u.x, y: 0, z: u.z };
  }

  /** What the last frame cost the renderer: draw calls, shaders compiled so far, whether it multisamples, and the renderer. */
  renderStats(): { calls: number; programs: number; antialias: boolean; renderer: string } {
    const gl = this.renderer.getContext();
    return {
      calls: this.renderer.info.render.calls,
      programs: this.renderer.info.programs?.length ?? 0,
      antialias: !!gl.getContextAttributes()?.antialias,
      renderer: rendererName(gl),
    };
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
    beacons: { id: string; position: Vec3; yaw: number }[];
    trails: Record<string, number>;
    layers: { map: boolean; path: boolean };
    routes: Record<string, number>;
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

  /** ``text`` names ``owner``, ``base`` above ``anchor``: a tag on the page, a sprite in AR. */
  private tagged(anchor: Object3D, base: number, text: string, color: string, owner: Picked): Tag {
    const t: Tag = { anchor, base, text, color, owner, sprite: null };
    this.tags.push(t);
    if (!this.tagsShown) this.showSprite(t);
    return t;
  }

  /** Takes a label's or beacon's group out of the scene, and its name (with any AR sprite) with it. */
  private drop(g: Group): void {
    this.target.remove(g);
    for (const t of this.tags.filter((x) => x.anchor === g)) this.untag(t);
  }

  private untag(t: Tag): void {
    this.tags = this.tags.filter((x) => x !== t);
    if (t.sprite) {
      t.anchor.remove(t.sprite);
      t.sprite.material.map?.dispose();
      t.sprite.material.dispose();
    }
  }

  /** A tag's sprite, made on first use: the page never needs one (each is a canvas and a texture). */
  private showSprite(t: Tag): void {
    if (!t.sprite) {
      t.sprite = textSprite(t.text, t.color);
      t.sprite.position.y = t.base;
      t.anchor.add(t.sprite);
    }
    t.sprite.visible = true;
  }

  /** The page's tags this frame: each where its sprite would be, kept off the beacons' arrows and the marker. */
  private drawTags(): void {
    const w = this.canvas.clientWidth || 800,
      h = this.canvas.clientHeight || 600;
    const marker = this.target.getObjectByName("marker");
    const keepClear: Rect[] = [...this.beacons.values(), ...(marker ? [marker] : [])].map((g) =>
      this.screenRect(g, 0.2, 0.2),
    );
    const items: TagItem<Picked>[] = [];
    const at = new Vector3();
    for (const t of this.tags) {
      t.anchor.localToWorld(at.set(0, t.base, 0));
      const d = at.distanceTo(this.camera.position);
      const v = at.project(this.camera);
      if (v.z > 1) continue; // behind the camera
      items.push({ text: t.text, color: t.color, x: ((v.x + 1) / 2) * w, y: ((1 - v.y) / 2) * h, d, owner: t.owner });
    }
    this.tagLayer.draw(items, keepClear, w, h);
  }

  /** Where each tag ended up on the screen (tests check that none overlaps another). */
  tagRects(): { text: string; x0: number; x1: number; y0: number; y1: number }[] {
    return this.tagLayer.rects.map(({ item, x0, x1, y0, y1 }) => ({ text: item.text, x0, x1, y0, y1 }));
  }

  /** Metres per canvas pixel at distance ``d`` from the camera. */
  private metresPerPx(d: number): number {
    return (2 * d * Math.tan((this.camera.fov * Math.PI) / 360)) / (this.canvas.clientHeight || 600);
  }

  /** The canvas-pixel box of a camera-facing rectangle (half sizes in metres) at ``o``, and its distance. */
  private screenRect(
    o: Object3D,
    halfW: number,
    halfH: number,
  ): { x0: number; x1: number; y0: number; y1: number; d: number } {
    const p = o.getWorldPosition(new Vector3());
    const d = p.distanceTo(this.camera.position);
    const v = p.clone().project(this.camera);
    const x = ((v.x + 1) / 2) * (this.canvas.clientWidth || 800),
      y = ((1 - v.y) / 2) * (this.canvas.clientHeight || 600);
    const k = this.metresPerPx(d);
    return { x0: x - halfW / k, x1: x + halfW / k, y0: y - halfH / k, y1: y + halfH / k, d };
  }

  render(): void {
    const started = performance.now();
    const colour = (id: string) => (id === this.selected ? SELECTED : this.unreachable.has(id) ? UNREACHABLE : BEACON);
    this.beaconDraw.sync(this.beacons.values(), (g) => colour(g.userData.id));
    this.pinDraw.sync(this.labels.values(), () => PIN);
    const page = !this.renderer.xr.isPresenting;
    if (page !== this.tagsShown) {
      this.tagsShown = page;
      for (const t of this.tags)
        if (page) {
          if (t.sprite) t.sprite.visible = false;
        } else this.showSprite(t);
      if (!page) this.tagLayer.clear();
    }
    if (page) {
      this.scene.updateMatrixWorld();
      this.drawTags();
    }
    const laidOut = performance.now();
    this.renderer.info.reset(); // a frame's figures count both draws
    this.renderer.render(this.scene, this.camera);
    if (page) {
      this.renderer.autoClear = false; // the tags go over the frame just drawn
      this.renderer.render(this.tagLayer.scene, this.tagLayer.camera);
      this.renderer.autoClear = true;
    }
    if (FRAME_TIMING) {
      // ours: the instances' sync and the tags' layout; three.js's draw calls (and, under a
      // software renderer, the rasteriser behind them) apart
      performance.measure("mrpos:frame-ours", { start: started, end: laidOut });
      performance.measure("mrpos:frame-draw", { start: laidOut, end: performance.now() });
    }
  }

  /**
   * The first frame, once the room is known. Before it nothing is drawn: a frame of the empty
   * floor would compile half the shaders (a software renderer's costliest work) while the room's
   * answer waited behind it. (three.js's compileAsync compiles hidden objects' shaders too: slower.)
   */
  show(): void {
    if (this.shown) return;
    this.shown = true;
    this.render();
  }

  /** Draw once at the next animation frame: the page renders only when something changed. */
  invalidate(): void {
    if (this.pending || !this.shown) return;
    this.pending = true;
    requestAnimationFrame((now) => {
      this.pending = false;
      if (this.renderer.xr.isPresenting) return;
      // consecutive frames of a drag that came later than 30 fps would: the renderer cannot keep up
      if (this.moving && this.lastFrame && now - this.lastFrame > 34) this.slowFrames++;
      this.lastFrame = now;
      if (this.slowFrames >= 3) this.slowRenderer = true;
      // once half, half until the drag ends: each change of resolution reallocates the drawing buffer
      const ratio = this.moving && this.slowRenderer ? this.fullRatio / 2 : this.fullRatio;
      if (this.renderer.getPixelRatio() !== ratio) {
        this.renderer.setPixelRatio(ratio);
        this.renderer.setSize(this.canvas.clientWidth || 800, this.canvas.clientHeight || 600, false);
      }
      this.render();
    });
  }
}
