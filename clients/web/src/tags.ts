// Name tags in screen space: page elements over the scene, placed each frame, with leader lines.
// The WebGL renderer draws none of them (a sprite per tag cost a draw call each, and a software
// renderer pays for every one); tags keep one pixel size, so they read at any zoom.

export interface Rect { x0: number; x1: number; y0: number; y1: number }

/** A tag to place: its text and colour, the canvas pixel it belongs at, its distance from the
 * camera, and what it names (picking a tag picks that). */
export interface TagItem<T = unknown> { text: string; color: string; x: number; y: number; d: number; owner: T }

/** Where a tag was put; ``raised`` when it left its own place (it is then joined to it by a leader). */
export interface PlacedTag<T = unknown> extends Rect { item: TagItem<T>; raised: boolean }

const FONT = "14px system-ui, sans-serif";
const HEIGHT = 22, PAD = 7; // px: a tag's height, the text's margin left and right
const STEP = HEIGHT + 2, RAISES = 12; // a tag that would cover another climbs this far, this often
const MARGIN = 4; // px kept from the canvas edges

const overlaps = (a: Rect, b: Rect) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;

/**
 * Greedy placement: nearest tags first keep their place; a tag past the canvas edge slides back
 * along it; one that would cover a tag already placed or a ``keepClear`` box climbs the screen
 * until it is free; one that finds no room within its steps is left out (the inspector still
 * names it). ``widths`` are the tags' widths in px.
 */
export function placeTags<T>(items: TagItem<T>[], widths: number[], keepClear: Rect[], width: number): PlacedTag<T>[] {
  const taken = [...keepClear];
  const order = items.map((item, i) => ({ item, w: widths[i] })).sort((a, b) => a.item.d - b.item.d);
  const out: PlacedTag<T>[] = [];
  for (const { item, w } of order) {
    const x0 = Math.min(Math.max(item.x - w / 2, MARGIN), Math.max(MARGIN, width - MARGIN - w));
    let r: Rect = { x0, x1: x0 + w, y0: item.y - HEIGHT / 2, y1: item.y + HEIGHT / 2 };
    const at = r;
    for (let k = 1; k <= RAISES && taken.some((t) => overlaps(r, t)); k++) r = { ...at, y0: at.y0 - k * STEP, y1: at.y1 - k * STEP };
    if (taken.some((t) => overlaps(r, t))) continue; // no room left near its place: a name over another reads as neither
    taken.push(r);
    out.push({ ...r, item, raised: r.y0 !== at.y0 });
  }
  return out;
}

export class TagLayer<T> {
  /**
   * Every tag and leader is a small element of its own layer, moved by the compositor: nothing is
   * repainted as the camera moves, and nothing full-screen is blended over the scene (a software
   * compositor pays for every pixel of a layer, however transparent).
   */
  readonly root = document.createElement("div");
  private tags = new Map<string, HTMLElement>(); // by colour, text and which of the same it is
  private leaders: HTMLElement[] = [];
  private measure = document.createElement("canvas").getContext("2d")!;
  private widths = new Map<string, number>();
  private placed: PlacedTag<T>[] = [];

  constructor(after: HTMLElement) {
    this.root.id = "tags";
    this.root.setAttribute("aria-hidden", "true"); // the scene's own label describes the room
    after.after(this.root);
  }

  /** The width in px the tag for ``text`` takes. */
  width(text: string): number {
    let w = this.widths.get(text);
    if (w === undefined) {
      this.measure.font = FONT;
      w = Math.ceil(this.measure.measureText(text).width) + 2 * PAD;
      this.widths.set(text, w);
    }
    return w;
  }

  /** Place and show ``items`` over a canvas of ``width`` CSS px. */
  draw(items: TagItem<T>[], keepClear: Rect[], width: number): void {
    this.placed = placeTags(items, items.map((t) => this.width(t.text)), keepClear, width);
    // each tag keeps its own element while it is shown: only its transform changes as the camera
    // moves (an element handed another tag when the nearest-first order changes is laid out and
    // painted again, which in a drag was every frame)
    const shown = new Set<HTMLElement>();
    const seen = new Map<string, number>();
    for (const p of this.placed) {
      const same = `${p.item.color} ${p.item.text}`;
      const n = seen.get(same) ?? 0;
      seen.set(same, n + 1);
      const key = `${same} ${n}`;
      const el = this.tags.get(key) ?? this.newTag(key, p);
      el.style.transform = `translate(${p.x0.toFixed(1)}px, ${p.y0.toFixed(1)}px)`;
      el.hidden = false;
      shown.add(el);
    }
    for (const [key, el] of this.tags) {
      if (shown.has(el)) continue;
      el.hidden = true;
      if (this.tags.size > 2 * shown.size + 32) { el.remove(); this.tags.delete(key); } // renamed and removed places
    }
    // a leader: a one-pixel bar from the tag's place up to the tag, turned to point at it and
    // stretched to reach it by its transform alone (a new height would lay it out and paint it again)
    const raised = this.placed.filter((p) => p.raised);
    raised.forEach((p, i) => {
      const el = this.leaders[i] ?? this.newLeader();
      const dx = (p.x0 + p.x1) / 2 - p.item.x, dy = p.y1 - p.item.y;
      el.style.transform = `translate(${p.item.x.toFixed(1)}px, ${p.item.y.toFixed(1)}px) rotate(${Math.atan2(-dx, dy).toFixed(4)}rad) scaleY(${Math.hypot(dx, dy).toFixed(1)})`;
      el.hidden = false;
    });
    for (let i = raised.length; i < this.leaders.length; i++) this.leaders[i].hidden = true;
  }

  /** Nothing shown (in AR the scene's own sprites carry the names). */
  clear(): void {
    for (const el of [...this.tags.values(), ...this.leaders]) el.hidden = true;
    this.placed = [];
  }

  /** Where the last frame put each tag, in canvas px. */
  get rects(): readonly PlacedTag<T>[] { return this.placed; }

  /** The nearest tag shown over canvas pixel (x, y), if any. */
  at(x: number, y: number): PlacedTag<T> | null {
    let best: PlacedTag<T> | null = null;
    for (const p of this.placed) if (x >= p.x0 && x <= p.x1 && y >= p.y0 && y <= p.y1 && (!best || p.item.d < best.item.d)) best = p;
    return best;
  }

  /** A tag element sized by the constants placement reckons with (the style sheet leaves them to this). */
  private newTag(key: string, p: PlacedTag<T>): HTMLElement {
    const el = document.createElement("span");
    el.className = "tag";
    el.style.font = FONT;
    el.style.lineHeight = el.style.height = `${HEIGHT}px`;
    el.style.padding = `0 ${PAD}px`;
    el.textContent = p.item.text;
    el.style.color = p.item.color;
    el.style.width = `${p.x1 - p.x0}px`;
    this.root.append(el);
    this.tags.set(key, el);
    return el;
  }

  private newLeader(): HTMLElement {
    const el = document.createElement("span");
    el.className = "leader";
    this.root.append(el);
    this.leaders.push(el);
    return el;
  }
}
