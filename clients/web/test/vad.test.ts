import { describe, expect, it } from "vitest";
import { Vad, levelDb, thresholdFor } from "../src/vad";

const RATE = 16000;
const noise = (s: number, amp: number) =>
  Float32Array.from({ length: Math.round(RATE * s) }, () => (Math.random() * 2 - 1) * amp);
const voice = (s: number, amp = 0.2) =>
  Float32Array.from(
    { length: Math.round(RATE * s) },
    (_, i) => amp * Math.sin((2 * Math.PI * 220 * i) / RATE) * (0.6 + 0.4 * Math.sin(i / 400)),
  );
const cat = (...xs: Float32Array[]) => {
  const out = new Float32Array(xs.reduce((n, x) => n + x.length, 0));
  let k = 0;
  for (const x of xs) {
    out.set(x, k);
    k += x.length;
  }
  return out;
};

// start, end and dropped; the pauses between have their own tests below
const kinds = (events: { type: string }[]) => events.map((e) => e.type).filter((t) => t !== "pause");

describe("vad", () => {
  it("finds one command in quiet, with pre-roll, ending after the silence", () => {
    const v = new Vad();
    const events = v.feed(cat(noise(1, 0.001), voice(1.2), noise(1.5, 0.001))).filter((e) => e.type !== "pause");
    expect(kinds(events)).toEqual(["start", "end"]);
    const [start, end] = events as unknown as [{ at: number }, { at: number; audio: Float32Array; cut: boolean }];
    expect(start.at).toBeGreaterThan(0.6);
    expect(start.at).toBeLessThan(1.0); // pre-roll: begins before the voice does
    expect(end.cut).toBe(false);
    expect(end.audio.length / RATE).toBeGreaterThan(1.2);
    expect(end.at).toBeLessThan(3.0);
  });

  it("reports every event of a chunk, not only the first", () => {
    const v = new Vad();
    const two = cat(noise(0.5, 0.001), voice(0.6), noise(1, 0.001), voice(0.6), noise(1, 0.001));
    expect(kinds(v.feed(two))).toEqual(["start", "end", "start", "end"]);
  });

  it("never keeps a command open past its maximum length in steady noise", () => {
    const v = new Vad({ maxS: 8 });
    const events = v.feed(voice(30, 0.1));
    const ends = events.filter((e) => e.type === "end") as { audio: Float32Array; cut: boolean }[];
    expect(ends.length).toBeGreaterThanOrEqual(3);
    expect(ends[0].cut).toBe(true);
    expect(ends[0].audio.length / RATE).toBeLessThanOrEqual(8.01);
  });

  it("drops a click and keeps the hysteresis through a soft syllable", () => {
    const v = new Vad();
    // a click is no command so far either: no pause is handed on for it
    expect(v.feed(cat(noise(0.5, 0.001), voice(0.08), noise(1.2, 0.001))).map((e) => e.type)).toEqual([
      "start",
      "dropped",
    ]);
    const soft = cat(voice(0.5), voice(0.3, 0.006), voice(0.5), noise(1, 0.001)); // -47 dBFS dip, above release
    expect(new Vad().feed(soft).filter((e) => e.type === "end").length).toBe(1);
  });

  it("calibration puts the threshold 10 dB above the room", () => {
    const room = noise(2, 0.01);
    const db = levelDb(room);
    expect(db).toBeLessThan(-40);
    expect(thresholdFor(db)).toBeCloseTo(db + 10, 5);
    expect(thresholdFor(-90)).toBe(-55);
  });

  it("push-to-talk opens and closes a command whatever the level", () => {
    const v = new Vad();
    v.feed(noise(0.5, 0.001));
    expect(v.force().type).toBe("start");
    v.feed(noise(0.5, 0.001));
    const end = v.flush();
    expect(end?.type).toBe("end");
  });
});

describe("vad: short commands and a held key", () => {
  it("keeps a crisp one-syllable command of 0.2 s (the onset frames are voice too)", () => {
    const events = new Vad().feed(cat(noise(0.5, 0.001), voice(0.2), noise(1.2, 0.001)));
    expect(kinds(events)).toEqual(["start", "end"]);
  });

  it("push-to-talk held through a pause stays open until it is released", () => {
    const v = new Vad();
    v.feed(noise(0.5, 0.001));
    v.force();
    const during = v.feed(cat(voice(0.4), noise(2.0, 0.001), voice(0.4)));
    expect(kinds(during)).toEqual([]); // 2 s of silence while held ends nothing
    const end = v.flush();
    expect(end?.type).toBe("end");
    expect((end as { audio: Float32Array }).audio.length / RATE).toBeGreaterThan(2.8);
    // released, the level-driven VAD is back: silence ends the next command
    expect(kinds(v.feed(cat(voice(0.5), noise(1.2, 0.001))))).toEqual(["start", "end"]);
  });
});

describe("vad: pauses", () => {
  const prefixOf = (a: Float32Array, b: Float32Array) => a.length <= b.length && a.every((x, i) => x === b[i]);

  it("hands on the command so far once its voice pauses, and then the whole command", () => {
    const events = new Vad().feed(cat(noise(0.5, 0.001), voice(1.2), noise(1.5, 0.001)));
    expect(events.map((e) => e.type)).toEqual(["start", "pause", "end"]);
    const [, pause, end] = events as unknown as [
      unknown,
      { at: number; audio: Float32Array },
      { at: number; audio: Float32Array },
    ];
    expect(pause.at).toBeGreaterThan(1.7 + 0.2);
    expect(pause.at).toBeLessThan(1.7 + 0.3); // 0.25 s of the silence: 0.35 s before the command ends
    expect(end.at - pause.at).toBeCloseTo(0.35, 1);
    expect(prefixOf(pause.audio, end.audio)).toBe(true); // sample for sample, as the server checks
  });

  it("pauses again only after more voice, and a held key pauses too", () => {
    const events = new Vad().feed(cat(noise(0.5, 0.001), voice(0.6), noise(0.4, 0.001), voice(0.6), noise(1, 0.001)));
    expect(events.map((e) => e.type)).toEqual(["start", "pause", "pause", "end"]);
    const held = new Vad();
    held.feed(noise(0.5, 0.001));
    held.force();
    expect(held.feed(noise(1, 0.001)).map((e) => e.type)).toEqual([]); // silence alone is no pause
    expect(held.feed(cat(voice(0.6), noise(0.5, 0.001))).map((e) => e.type)).toEqual(["pause"]);
    expect(held.flush()?.type).toBe("end");
  });
});
