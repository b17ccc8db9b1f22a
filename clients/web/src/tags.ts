import {
  BufferAttribute,
  BufferGeometry,
  CanvasTexture,
  DynamicDrawUsage,
  LineBasicMaterial,
  LineSegments,
  LinearFilter,
  Mesh,
  MeshBasicMaterial,
  OrthographicCamera,
  Scene,
  SRGBColorSpace,
} from "three";

// Name tags in screen space, placed each frame, with leader lines: drawn by the scene's renderer
// over its frame in two draws (all tags, all leaders), at one pixel size at any zoom. Not page
// elements: moving 56 tag layers each frame made a drag late on 15-26 % of its frames under a
// software compositor (8-18 % so); not a sprite each: a draw call each.

/** A canvas's 2D context: every browser the page supports has one, so its absence is a fault. */
export function canvas2d(c: HTMLCanvasElement): CanvasRenderingContext2D {
  const ctx = c.getContext("2d");
  if (!ctx) throw new Error("this browser gives the page no 2D canvas");
  return ctx;
}

export interface Rect {
  x0: number;
  x1: number;
  y0: number;
  y1: number;
}

/** A tag to place: its text and colour, the canvas pixel it belongs at, its distance from the
 * camera, and what it names (picking a tag picks that). */
export interface TagItem<T = unknown> {
  text: string;
  color: string;
  x: number;
  y: number;
  d: number;
  owner: T;
}

/** Where a tag was put; ``raised`` when it left its own place (it is then joined to it by a leader). */
export interface PlacedTag<T = unknown> extends Rect {
  item: TagItem<T>;
  raised: boolean;
}

const FONT = "14px system-ui, sans-serif";
export const TAG_BACKGROUND = "rgba(20,24,32,0.85)"; // AR's sprites are painted on it too
const LEADER = 0x8a93a6;
const ATLAS_WIDTH = 1024,
  MAX_ATLAS = 4096; // CSS px
const HEIGHT = 22,
  PAD = 7; // px: a tag's height, the text's margin left and right
const STEP = HEIGHT + 2,
  RAISES = 12; // a tag that would cover another climbs this far, this often
const MARGIN = 4; // px kept from the canvas edges

const overlaps = (a: Rect, b: Rect) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;

/**
 * Greedy placement: nearest tags first keep their place; a tag past the canvas edge slides back
 * along it; one that would cover a tag already placed or a ``keepClear`` box climbs the screen
 * until it is free; one that finds no room within its steps is left out (the inspector still
 * names it). ``widths`` are the tags' widths in px.
 */
export function placeTags<T>(items: TagItem<T>[], widths: number[], keepClear: Rect[], width: number): PlacedTag<T>[] {
  const taken = new RectGrid();
  for (const r of keepClear) taken.add(r);
  const order = items.map((item, i) => ({ item, w: widths[i] })).sort((a, b) => a.item.d - b.item.d);
  const out: PlacedTag<T>[] = [];
  for (const { item, w } of order) {
    const x0 = Math.min(Math.max(item.x - w / 2, MARGIN), Math.max(MARGIN, width - MARGIN - w));
    let r: Rect = { x0, x1: x0 + w, y0: item.y - HEIGHT / 2, y1: item.y + HEIGHT / 2 };
    const at = r;
    for (let k = 1; k <= RAISES && taken.hits(r); k++) r = { ...at, y0: at.y0 - k * STEP, y1: at.y1 - k * STEP };
    if (taken.hits(r)) continue; // no room left near its place: a name over another reads as neither
    taken.add(r);
    out.push({ ...r, item, raised: r.y0 !== at.y0 });
  }
  return out;
}

/**
 * The rectangles taken so far, bucketed by the screen cells they cover: a tag is tested against
 * those near it only, so laying out n tags costs about n, not n² (1,000 beacons took 13 ms a frame
 * with every tag tested against every rectangle).
 */
export class RectGrid {
  private readonly cells = new Map<number, Rect[]>();
  constructor(private readonly size = 64) {}

  private *keys(r: Rect): Generator<number> {
    const s = this.size;
    for (let cx = Math.floor(r.x0 / s); cx <= Math.floor(r.x1 / s); cx++)
      for (let cy = Math.floor(r.y0 / s); cy <= Math.floor(r.y1 / s); cy++) yield (cx + 32768) * 65536 + (cy + 32768);
  }

  add(r: Rect): void {
    for (const k of this.keys(r)) {
      const bucket = this.cells.get(k);
      if (bucket) bucket.push(r);
      else this.cells.set(k, [r]);
    }
  }

  /** Whether ``r`` overlaps any rectangle added. */
  hits(r: Rect): boolean {
    for (const k of this.keys(r)) for (const t of this.cells.get(k) ?? []) if (overlaps(r, t)) return true;
    return false;
  }
}

export class TagLayer<T> {
  /** Drawn after the scene, in CSS px with y down (the camera is the canvas). */
  readonly scene = new Scene();
  readonly camera = new OrthographicCamera(0, 1, 0, -1, -1, 1);
  private atlas: TagAtlas;
  private quads: Mesh<BufferGeometry, MeshBasicMaterial>;
  private leaders: LineSegments<BufferGeometry, LineBasicMaterial>;
  private capacity = 0;
  private placed: PlacedTag<T>[] = [];

  /** ``pixelRatio``: the canvas's device pixels per CSS px, at which tags are painted. */
  constructor(pixelRatio: number) {
    this.atlas = new TagAtlas(pixelRatio);
    this.quads = new Mesh(
      new BufferGeometry(),
      new MeshBasicMaterial({ map: this.atlas.texture, transparent: true, depthTest: false, depthWrite: false }),
    );
    this.leaders = new LineSegments(
      new BufferGeometry(),
      new LineBasicMaterial({ color: LEADER, depthTest: false, depthWrite: false }),
    );
    for (const o of [this.quads, this.leaders]) o.frustumCulled = false; // bounds change every frame
    this.scene.add(this.leaders, this.quads);
    this.grow(64);
  }

  /** The width in px the tag for ``text`` takes. */
  width(text: string): number {
    return this.atlas.width(text);
  }

  /** Place ``items`` over a canvas of ``width`` × ``height`` CSS px; the next draw of :attr:`scene` shows them. */
  draw(items: TagItem<T>[], keepClear: Rect[], width: number, height: number): void {
    this.placed = placeTags(
      items,
      items.map((t) => this.width(t.text)),
      keepClear,
      width,
    );
    if (this.placed.length > this.capacity) this.grow(2 * this.placed.length);
    Object.assign(this.camera, { left: 0, right: width, top: 0, bottom: -height });
    this.camera.updateProjectionMatrix();
    const slots = this.atlas.slots(this.placed.map((p) => p.item));
    this.quads.material.map = this.atlas.texture; // a taller atlas is a new texture
    const xyz = this.quads.geometry.getAttribute("position") as BufferAttribute,
      uv = this.quads.geometry.getAttribute("uv") as BufferAttribute;
    const line = this.leaders.geometry.getAttribute("position") as BufferAttribute;
    let raised = 0;
    this.placed.forEach((p, i) => {
      // whole pixels: the atlas holds each tag at the canvas's own scale, sampled 1:1
      const x0 = Math.round(p.x0),
        y0 = Math.round(p.y0),
        x1 = x0 + (p.x1 - p.x0),
        y1 = y0 + HEIGHT;
      const s = slots[i];
      xyz.array.set([x0, -y0, 0, x1, -y0, 0, x1, -y1, 0, x0, -y1, 0], i * 12);
      uv.array.set([s.u0, s.v0, s.u1, s.v0, s.u1, s.v1, s.u0, s.v1], i * 8);
      if (p.raised) line.array.set([p.item.x, -p.item.y, 0, (x0 + x1) / 2, -y1, 0], 6 * raised++); // from its place up to the tag
    });
    this.quads.geometry.setDrawRange(0, this.placed.length * 6);
    this.leaders.geometry.setDrawRange(0, raised * 2);
    xyz.needsUpdate = uv.needsUpdate = line.needsUpdate = true;
    this.scene.visible = true;
  }

  /** Nothing shown (in AR the scene's own sprites carry the names). */
  clear(): void {
    this.scene.visible = false;
    this.placed = [];
  }

  /** Where the last frame put each tag, in canvas px. */
  get rects(): readonly PlacedTag<T>[] {
    return this.placed;
  }

  /** The nearest tag shown over canvas pixel (x, y), if any. */
  at(x: number, y: number): PlacedTag<T> | null {
    let best: PlacedTag<T> | null = null;
    for (const p of this.placed)
      if (x >= p.x0 && x <= p.x1 && y >= p.y0 && y <= p.y1 && (!best || p.item.d < best.item.d)) best = p;
    return best;
  }

  /** Room for ``n`` tags and their leaders. */
  private grow(n: number): void {
    this.capacity = n;
    const quads = new BufferGeometry();
    quads.setAttribute("position", new BufferAttribute(new Float32Array(n * 12), 3).setUsage(DynamicDrawUsage));
    quads.setAttribute("uv", new BufferAttribute(new Float32Array(n * 8), 2).setUsage(DynamicDrawUsage));
    quads.setIndex(Array.from({ length: n * 6 }, (_, k) => [0, 2, 1, 0, 3, 2][k % 6] + 4 * Math.floor(k / 6))); // facing the camera, y down
    const lines = new BufferGeometry();
    lines.setAttribute("position", new BufferAttribute(new Float32Array(n * 6), 3).setUsage(DynamicDrawUsage));
    this.quads.geometry.dispose();
    this.leaders.geometry.dispose();
    this.quads.geometry = quads;
    this.leaders.geometry = lines;
  }
}

interface Slot {
  u0: number;
  v0: number;
  u1: number;
  v1: number;
}
const NOWHERE: Slot = { u0: 0, v0: 0, u1: 0, v1: 0 };

/**
 * Every tag shown, painted once into one texture (rows of tags, at the screen's pixel ratio). A
 * tag not yet in it is painted in where there is room; when there is none, it starts over with
 * the tags of this frame, twice as tall if they need it.
 */
class TagAtlas {
  private canvas = document.createElement("canvas");
  private ctx = canvas2d(this.canvas);
  texture = new CanvasTexture(this.canvas);
  private widths = new Map<string, number>();
  private painted = new Map<string, Slot>();
  private x = 0;
  private y = 0; // the next free spot, in atlas px

  constructor(private readonly scale: number) {
    this.resize(256);
  }

  width(text: string): number {
    let w = this.widths.get(text);
    if (w === undefined) {
      this.ctx.font = FONT;
      w = Math.ceil(this.ctx.measureText(text).width) + 2 * PAD;
      this.widths.set(text, w);
    }
    return w;
  }

  /** Each item's place in the texture, painting in those not yet there. */
  slots(items: { text: string; color: string }[]): Slot[] {
    const key = (t: { text: string; color: string }) => `${t.color} ${t.text}`;
    const paintAll = () => items.every((t) => this.painted.has(key(t)) || this.paint(t.text, t.color, key(t)));
    if (!items.every((t) => this.painted.has(key(t)))) {
      if (!paintAll()) {
        let tall = this.canvas.height / this.scale;
        this.resize(tall); // this frame's tags only
        while (!paintAll() && tall < MAX_ATLAS) this.resize((tall *= 2));
      }
      this.texture.needsUpdate = true;
    }
    return items.map((t) => this.painted.get(key(t)) ?? NOWHERE); // a tag past the atlas's room is left undrawn
  }

  /** Empty, ``tall`` CSS px tall (a new size is a new texture: a texture's storage keeps its size). */
  private resize(tall: number): void {
    this.painted.clear();
    this.x = this.y = 0;
    if (this.canvas.height !== tall * this.scale) {
      this.canvas.width = ATLAS_WIDTH * this.scale;
      this.canvas.height = tall * this.scale;
      this.texture.dispose();
      this.texture = new CanvasTexture(this.canvas);
      this.texture.colorSpace = SRGBColorSpace; // painted in the page's colours
      this.texture.generateMipmaps = false; // drawn 1:1
      this.texture.minFilter = this.texture.magFilter = LinearFilter;
    } else this.ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
  }

  /** Paint a tag at the next free spot; false when the atlas has no room for it. */
  private paint(text: string, color: string, key: string): boolean {
    const w = this.width(text),
      s = this.scale,
      W = this.canvas.width,
      H = this.canvas.height;
    if (this.x + w * s > W) {
      this.x = 0;
      this.y += HEIGHT * s;
    }
    if (w * s > W || this.y + HEIGHT * s > H) return false;
    const ctx = this.ctx,
      x = this.x,
      y = this.y;
    ctx.setTransform(s, 0, 0, s, x, y);
    ctx.fillStyle = TAG_BACKGROUND;
    ctx.fillRect(0, 0, w, HEIGHT);
    ctx.font = FONT;
    ctx.fillStyle = color;
    ctx.textBaseline = "middle";
    ctx.fillText(text, PAD, HEIGHT / 2 + 1);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    // v grows up the texture (it is flipped on upload): a slot's top row is its higher v
    this.painted.set(key, { u0: x / W, u1: (x + w * s) / W, v0: 1 - y / H, v1: 1 - (y + HEIGHT * s) / H });
    this.x += w * s;
    return true;
  }
}
