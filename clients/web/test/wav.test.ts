import { describe, expect, it } from "vitest";
import { StreamResampler, decodeWav, encodeWav, resample } from "../src/wav";

const tone = (hz: number, rate: number, s: number) =>
  Float32Array.from({ length: Math.round(rate * s) }, (_, i) => 0.5 * Math.sin((2 * Math.PI * hz * i) / rate));

describe("wav", () => {
  it("encodes 16 kHz mono PCM16 that reads back", () => {
    const x = tone(440, 16000, 0.5);
    const buf = encodeWav(x);
    expect(buf.byteLength).toBe(44 + x.length * 2);
    const head = new TextDecoder().decode(new Uint8Array(buf, 0, 16));
    expect(head.startsWith("RIFF") && head.includes("WAVEfmt ")).toBe(true);
    const { rate, samples } = decodeWav(buf);
    expect(rate).toBe(16000);
    expect(samples.length).toBe(x.length);
    for (let i = 0; i < x.length; i += 97) expect(Math.abs(samples[i] - x[i])).toBeLessThan(1e-4);
  });

  it("clips what is out of range instead of wrapping", () => {
    const { samples } = decodeWav(encodeWav(Float32Array.from([2, -2])));
    expect(samples[0]).toBeCloseTo(0.99997, 4);
    expect(samples[1]).toBe(-1);
  });

  it("resamples 48 kHz and 44.1 kHz to 16 kHz keeping the length and the pitch", () => {
    for (const from of [48000, 44100]) {
      const y = resample(tone(440, from, 1), from);
      expect(Math.abs(y.length - 16000)).toBeLessThanOrEqual(1);
      // zero crossings of a 440 Hz tone: 880 a second
      let crossings = 0;
      for (let i = 1; i < y.length; i++) if (y[i - 1] < 0 !== y[i] < 0) crossings++;
      expect(Math.abs(crossings - 880)).toBeLessThan(6);
    }
  });

  it("a stream of blocks gives what one call gives", () => {
    const x = tone(300, 44100, 0.7);
    const whole = resample(x, 44100);
    const s = new StreamResampler(44100);
    const parts: number[] = [];
    for (let i = 0; i < x.length; i += 882) parts.push(...s.push(x.slice(i, i + 882)));
    expect(Math.abs(parts.length - whole.length)).toBeLessThanOrEqual(1);
    for (let i = 50; i < Math.min(parts.length, whole.length) - 1; i += 113)
      expect(Math.abs(parts[i] - whole[i])).toBeLessThan(1e-3);
  });
});
