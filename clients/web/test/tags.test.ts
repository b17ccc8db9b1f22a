import { describe, expect, it } from "vitest";
import { placeTags, type Rect, type TagItem } from "../src/tags";

const item = (text: string, x: number, y: number, d: number): TagItem<string> => ({
  text,
  color: "#fff",
  x,
  y,
  d,
  owner: text,
});
const overlap = (a: Rect, b: Rect) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;

describe("tag placement", () => {
  it("keeps the nearest tag in place and raises the one behind it clear of it", () => {
    const placed = placeTags([item("far", 400, 300, 9), item("near", 405, 302, 4)], [80, 80], [], 800);
    const near = placed.find((p) => p.item.text === "near")!,
      far = placed.find((p) => p.item.text === "far")!;
    expect(near.raised).toBe(false);
    expect((near.x0 + near.x1) / 2).toBe(405);
    expect(far.raised).toBe(true);
    expect(far.y1).toBeLessThanOrEqual(near.y0); // climbed the screen
    expect(overlap(near, far)).toBe(false);
  });

  it("keeps off the boxes it is told to keep clear (the beacons' arrows, the marker)", () => {
    const arrow = { x0: 380, x1: 420, y0: 290, y1: 320 };
    const [p] = placeTags([item("tag", 400, 300, 5)], [60], [arrow], 800);
    expect(p.raised).toBe(true);
    expect(overlap(p, arrow)).toBe(false);
  });

  it("slides a tag past the canvas edge back in whole", () => {
    const [left, right] = placeTags([item("left", 5, 100, 3), item("right", 795, 400, 3)], [120, 120], [], 800);
    expect(left.x0).toBeGreaterThanOrEqual(0);
    expect(right.x1).toBeLessThanOrEqual(800);
    expect(left.raised || right.raised).toBe(false);
  });

  it("never draws two tags over each other: in a crowd the nearest are placed, those with no room left out", () => {
    const items = Array.from({ length: 30 }, (_, i) =>
      item(`t${i}`, 300 + (i % 5) * 30, 500 + Math.floor(i / 5) * 10, i),
    );
    const placed = placeTags(
      items,
      items.map(() => 70),
      [],
      1280,
    );
    for (let i = 0; i < placed.length; i++)
      for (let j = i + 1; j < placed.length; j++) expect(overlap(placed[i], placed[j])).toBe(false);
    expect(placed.length).toBeGreaterThan(10);
    expect(placed.length).toBeLessThan(30);
    expect(placed.slice(0, 10).map((p) => p.item.text)).toEqual(items.slice(0, 10).map((t) => t.text)); // nearest first, all of them
  });
});

describe("the taken-rectangle grid", () => {
  it("places exactly as testing every tag against every rectangle does", () => {
    // a reference placement, the quadratic way the grid replaced
    const brute = (items: TagItem<string>[], widths: number[], keep: Rect[], width: number) => {
      const taken = [...keep];
      const out: Rect[] = [];
      const order = items.map((it, i) => ({ it, w: widths[i] })).sort((a, b) => a.it.d - b.it.d);
      for (const { it, w } of order) {
        const x0 = Math.min(Math.max(it.x - w / 2, 4), Math.max(4, width - 4 - w));
        let r: Rect = { x0, x1: x0 + w, y0: it.y - 11, y1: it.y + 11 };
        const at = r;
        for (let k = 1; k <= 12 && taken.some((t) => overlap(r, t)); k++)
          r = { ...at, y0: at.y0 - k * 24, y1: at.y1 - k * 24 };
        if (taken.some((t) => overlap(r, t))) continue;
        taken.push(r);
        out.push(r);
      }
      return out;
    };
    let seed = 7;
    const rand = () => (seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31;
    for (let round = 0; round < 20; round++) {
      const n = 50 + round * 20;
      const items = Array.from({ length: n }, (_, i) =>
        item(`t${i}`, rand() * 900 - 50, rand() * 700 - 50, rand() * 10),
      );
      const widths = items.map(() => 30 + rand() * 90);
      const keep = Array.from({ length: n }, () => {
        const x = rand() * 800,
          y = rand() * 600;
        return { x0: x - 8, x1: x + 8, y0: y - 8, y1: y + 8 };
      });
      const got = placeTags(items, widths, keep, 800).map(({ x0, x1, y0, y1 }) => ({ x0, x1, y0, y1 }));
      expect(got).toEqual(brute(items, widths, keep, 800));
    }
  });
});
