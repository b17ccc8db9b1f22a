// Microphone audio to what /v1/interactions takes: 16 kHz mono 16-bit PCM WAV.

export const RATE = 16000;

/**
 * Resample by linear interpolation after a box low-pass sized to the ratio; speech keeps what
 * whisper uses (below 8 kHz) and a 48 kHz microphone does not alias into it.
 */
export function resample(input: Float32Array, from: number, to: number = RATE): Float32Array {
  if (from === to) return input.slice();
  const ratio = from / to;
  let src = input;
  const box = Math.floor(ratio);
  if (box > 1) {
    src = new Float32Array(input.length);
    let acc = 0;
    for (let i = 0; i < input.length; i++) {
      acc += input[i];
      if (i >= box) acc -= input[i - box];
      src[i] = acc / Math.min(i + 1, box);
    }
  }
  const n = Math.floor(src.length / ratio);
  const out = new Float32Array(n);
  for (let i = 0; i < n; i++) {
    const pos = i * ratio,
      k = Math.floor(pos),
      f = pos - k;
    const a = src[k],
      b = k + 1 < src.length ? src[k + 1] : a;
    out[i] = a + (b - a) * f;
  }
  return out;
}

/** A RIFF/WAVE file of ``samples`` (floats in [-1, 1]) as 16-bit PCM, mono. */
export function encodeWav(samples: Float32Array, rate: number = RATE): ArrayBuffer {
  const buf = new ArrayBuffer(44 + samples.length * 2);
  const v = new DataView(buf);
  const text = (at: number, s: string) => {
    for (let i = 0; i < s.length; i++) v.setUint8(at + i, s.charCodeAt(i));
  };
  text(0, "RIFF");
  v.setUint32(4, 36 + samples.length * 2, true);
  text(8, "WAVE");
  text(12, "fmt ");
  v.setUint32(16, 16, true);
  v.setUint16(20, 1, true);
  v.setUint16(22, 1, true);
  v.setUint32(24, rate, true);
  v.setUint32(28, rate * 2, true);
  v.setUint16(32, 2, true);
  v.setUint16(34, 16, true);
  text(36, "data");
  v.setUint32(40, samples.length * 2, true);
  for (let i = 0; i < samples.length; i++) {
    const s = Math.max(-1, Math.min(1, samples[i]));
    v.setInt16(44 + i * 2, s < 0 ? s * 0x8000 : s * 0x7fff, true);
  }
  return buf;
}

/** Samples of a 16-bit PCM mono WAV (the inverse of encodeWav, for tests and replay). */
export function decodeWav(buf: ArrayBuffer): { rate: number; samples: Float32Array } {
  const v = new DataView(buf);
  let at = 12,
    rate = RATE;
  while (at + 8 <= v.byteLength) {
    const id = String.fromCharCode(v.getUint8(at), v.getUint8(at + 1), v.getUint8(at + 2), v.getUint8(at + 3));
    const size = v.getUint32(at + 4, true);
    if (id === "fmt ") rate = v.getUint32(at + 12, true);
    if (id === "data") {
      const n = Math.floor(size / 2),
        out = new Float32Array(n);
      for (let i = 0; i < n; i++) out[i] = v.getInt16(at + 8 + i * 2, true) / 0x8000;
      return { rate, samples: out };
    }
    at += 8 + size + (size % 2);
  }
  throw new Error("no data chunk in this WAV");
}

/** resample() for a stream of blocks: the filter and the fractional position carry across blocks. */
export class StreamResampler {
  private readonly ratio: number;
  private readonly box: number;
  private tail: number[] = []; // the last box - 1 inputs, for the running mean
  private pos = 0; // next output position, in input samples from the current block's start
  private last = 0; // the previous block's last filtered sample (position -1)

  constructor(
    readonly from: number,
    readonly to: number = RATE,
  ) {
    this.ratio = from / to;
    this.box = Math.max(1, Math.floor(this.ratio));
  }

  push(input: Float32Array): Float32Array {
    if (this.from === this.to) return input.slice();
    const n = input.length;
    const filtered = new Float32Array(n);
    const window = [...this.tail];
    let acc = window.reduce((a, b) => a + b, 0);
    for (let i = 0; i < n; i++) {
      window.push(input[i]);
      acc += input[i];
      if (window.length > this.box) acc -= window.shift() ?? 0;
      filtered[i] = acc / window.length;
    }
    this.tail = this.box > 1 ? window.slice(-(this.box - 1)) : [];
    const out: number[] = [];
    for (;;) {
      const k = Math.floor(this.pos),
        f = this.pos - k;
      if (k > n - 1 || (k === n - 1 && f > 0)) break; // needs the next block's first sample
      const a = k < 0 ? this.last : filtered[k];
      const b = k + 1 < n ? filtered[k + 1] : a;
      out.push(a + (b - a) * f);
      this.pos += this.ratio;
    }
    this.pos -= n;
    if (n) this.last = filtered[n - 1];
    return Float32Array.from(out);
  }
}
