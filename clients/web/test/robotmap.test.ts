import { describe, expect, it } from "vitest";
import { deflateSync } from "node:zlib";
import { blocks, decodeCells } from "../src/robotmap";
import { IDENTITY, mapToTarget, targetToMap } from "../src/frames";

const close = (a: number, b: number) => expect(Math.abs(a - b)).toBeLessThan(1e-9);

describe("robot map", () => {
  it("a map point lands in the target frame as map ← target says (identity: Unity (−y, z, x))", () => {
    const u = mapToTarget({ x: 2, y: -1, z: 0 }, IDENTITY);
    close(u.x, 1);
    close(u.y, 0);
    close(u.z, 2);
  });

  it("map → target undoes target → map for any map ← target", () => {
    const s = Math.sin(0.35),
      c = Math.cos(0.35);
    const mft = { translation: { x: 1.5, y: -0.5, z: 0 }, rotation: { x: 0, y: 0, z: s, w: c } };
    const target = { x: 0.7, y: 0, z: -1.9 };
    const inMap = targetToMap(target, { x: 0, y: 0, z: 0, w: 1 }, mft).position;
    const back = mapToTarget(inMap, mft);
    close(back.x, target.x);
    close(back.z, target.z);
  });

  it("decodes the API's int8+zlib+base64 cells with the browser's own inflate", async () => {
    const cells = Int8Array.from([0, 100, -1, 50]);
    const data = Buffer.from(deflateSync(Buffer.from(cells.buffer))).toString("base64");
    expect([...(await decodeCells(data))]).toEqual([0, 100, -1, 50]);
  });

  it("lays every known cell in exactly one block of its kind and no unknown cell in any", () => {
    const width = 37,
      height = 23;
    let seed = 7;
    const next = () => (seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31;
    // rooms as robots map them: free floor, wall runs, unknown outside, and speckle
    const cells = Int8Array.from({ length: width * height }, (_, i) => {
      const row = Math.floor(i / width),
        col = i % width,
        r = next();
      if (row > 18 || col > 33) return -1;
      if (row === 2 || col === 3 || r < 0.05) return 100;
      return r < 0.1 ? -1 : r < 0.15 ? 70 : r < 0.2 ? 30 : 0;
    });
    const cover = new Int8Array(cells.length);
    const found = blocks(cells, width);
    for (const b of found)
      for (let row = b.row; row < b.row + b.rows; row++)
        for (let col = b.col; col < b.col + b.cols; col++) {
          const v = cells[row * width + col];
          expect(v).toBeGreaterThanOrEqual(0);
          expect(v >= 65).toBe(b.occupied); // 70 is past Nav2's lethal 65, 30 is not
          cover[row * width + col]++;
        }
    cells.forEach((v, i) => expect(cover[i]).toBe(v < 0 ? 0 : 1));
    expect(found.length).toBeLessThan(cells.length / 2); // merged, not one per cell
  });

  it("a walled room is a handful of blocks", () => {
    const n = 400;
    const cells = Int8Array.from({ length: n * n }, (_, i) => {
      const row = Math.floor(i / n),
        col = i % n;
      return row < 4 || col < 4 || row >= n - 4 || col >= n - 4 ? 100 : row > 380 ? -1 : 0;
    });
    expect(blocks(cells, n).length).toBeLessThan(8);
  });
});
