import { describe, expect, it } from "vitest";
import { deflateSync } from "node:zlib";
import { decodeCells, paint } from "../src/robotmap";
import { IDENTITY, mapToTarget, targetToMap } from "../src/frames";

const close = (a: number, b: number) => expect(Math.abs(a - b)).toBeLessThan(1e-9);

describe("robot map", () => {
  it("a map point lands in the target frame as map ← target says (identity: Unity (−y, z, x))", () => {
    const u = mapToTarget({ x: 2, y: -1, z: 0 }, IDENTITY);
    close(u.x, 1); close(u.y, 0); close(u.z, 2);
  });

  it("map → target undoes target → map for any map ← target", () => {
    const s = Math.sin(0.35), c = Math.cos(0.35);
    const mft = { translation: { x: 1.5, y: -0.5, z: 0 }, rotation: { x: 0, y: 0, z: s, w: c } };
    const target = { x: 0.7, y: 0, z: -1.9 };
    const inMap = targetToMap(target, { x: 0, y: 0, z: 0, w: 1 }, mft).position;
    const back = mapToTarget(inMap, mft);
    close(back.x, target.x); close(back.z, target.z);
  });

  it("decodes the API's int8+zlib+base64 cells with the browser's own inflate", async () => {
    const cells = Int8Array.from([0, 100, -1, 50]);
    const data = Buffer.from(deflateSync(Buffer.from(cells.buffer))).toString("base64");
    expect([...(await decodeCells(data))]).toEqual([0, 100, -1, 50]);
  });

  it("paints free dark, occupied bright and unknown clear", () => {
    const px = paint(Int8Array.from([0, 100, -1, 70, 30]));
    const rgba = (i: number) => [...px.slice(i * 4, i * 4 + 4)];
    expect(rgba(2)[3]).toBe(0);
    expect(rgba(1)[3]).toBe(255);
    expect(rgba(1)[0]).toBeGreaterThan(rgba(0)[0] + 100); // occupied stands out from free
    expect(rgba(3)).toEqual(rgba(1)); // 70 is past Nav2's lethal 65
    expect(rgba(4)).toEqual(rgba(0));
  });
});
