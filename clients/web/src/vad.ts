// Energy voice-activity detection on 16 kHz audio: a command starts when the level rises above
// the room's noise for a few frames, ends after a stretch of silence, and never runs past a
// maximum length. The audio handed on includes a pre-roll, so a soft first syllable is kept.
// A pause (a shorter silence after voice) hands on the audio so far, so that the server can hear
// it while the silence goes on, and answer the command from that if nothing more is said.

export interface VadOptions {
  frameS: number; // analysis frame
  thresholdDb: number; // level (dBFS) a frame needs to count as speech
  releaseDb: number; // hysteresis: speech continues above threshold - release
  onsetFrames: number; // consecutive speech frames that start a command
  silenceS: number; // silence that ends it
  pauseS: number; // silence after voice that sends the audio so far ahead (less than silenceS)
  preRollS: number;
  maxS: number; // longest command (steady noise must not keep it open)
  minS: number; // shorter bursts (a click, a tap) are dropped; bench/vad_cutoff.py measured it
}

export const DEFAULTS: VadOptions = {
  frameS: 0.02,
  thresholdDb: -45,
  releaseDb: 6,
  onsetFrames: 3,
  silenceS: 0.6,
  // the server hears a command in 0.15-0.3 s: heard in the 0.35 s of silence still to come
  pauseS: 0.25,
  preRollS: 0.3,
  maxS: 8,
  minS: 0.12,
};

export type VadEvent =
  | { type: "start"; at: number } // seconds since the VAD's first sample
  | { type: "pause"; at: number; audio: Float32Array } // the command so far, its voice gone quiet for pauseS
  | { type: "end"; at: number; audio: Float32Array; cut: boolean; voicedS: number } // cut: stopped at maxS
  | { type: "dropped"; at: number; voicedS: number };

export function levelDb(x: Float32Array, from = 0, to = x.length): number {
  let sum = 0;
  for (let i = from; i < to; i++) sum += x[i] * x[i];
  return 10 * Math.log10(sum / Math.max(1, to - from) + 1e-12);
}

/** The threshold for a room whose noise measures ``noiseDb`` (Calibration): 10 dB above it. */
export const thresholdFor = (noiseDb: number) => Math.max(-55, Math.min(-20, noiseDb + 10));

export class Vad {
  readonly opts: VadOptions;
  private frame: number;
  private pending = new Float32Array(0);
  private ring: Float32Array[] = []; // pre-roll frames while idle
  private speech: Float32Array[] = [];
  private active = false;
  private run = 0; // consecutive loud frames (idle) or quiet frames (active)
  private frames = 0; // frames seen
  private startFrame = 0;
  private lead = 0; // frames at the head of the current command that are pre-roll, not voice
  private held = false; // push-to-talk: only the release (or maxS) ends the command
  private voicedSincePause = false; // a pause is only news after voice

  constructor(opts: Partial<VadOptions> = {}, rate = 16000) {
    this.opts = { ...DEFAULTS, ...opts };
    this.frame = Math.round(this.opts.frameS * rate);
  }

  get speaking(): boolean {
    return this.active;
  }

  setThreshold(db: number): void {
    (this.opts as VadOptions).thresholdDb = db;
  }

  /** Feed any amount of audio; every event it completes comes back, in order. */
  feed(chunk: Float32Array): VadEvent[] {
    const all = new Float32Array(this.pending.length + chunk.length);
    all.set(this.pending);
    all.set(chunk, this.pending.length);
    const events: VadEvent[] = [];
    let at = 0;
    for (; at + this.frame <= all.length; at += this.frame) {
      const ev = this.step(all.slice(at, at + this.frame));
      if (ev) events.push(ev);
    }
    this.pending = all.slice(at);
    return events;
  }

  /** End a command now (push-to-talk released); null when none was open. */
  flush(): VadEvent | null {
    this.held = false;
    if (!this.active) return null;
    return this.finish(false, true);
  }

  /** Open a command now, whatever the level (push-to-talk pressed). */
  force(): VadEvent {
    if (!this.active) this.open(0);
    this.held = true;
    return { type: "start", at: this.startFrame * this.opts.frameS };
  }

  /** ``loud``: the frames at the end of the pre-roll that were already voice (the onset). */
  private open(loud: number): void {
    this.active = true;
    this.speech = [...this.ring];
    this.lead = this.ring.length - loud;
    this.startFrame = this.frames - this.ring.length;
    this.ring = [];
    this.run = 0;
    this.voicedSincePause = loud > 0;
  }

  private step(f: Float32Array): VadEvent | null {
    const o = this.opts;
    const db = levelDb(f);
    this.frames++;
    if (!this.active) {
      this.ring.push(f);
      const keep = Math.round(o.preRollS / o.frameS);
      if (this.ring.length > keep) this.ring.shift();
      this.run = db >= o.thresholdDb ? this.run + 1 : 0;
      if (this.run >= o.onsetFrames) {
        this.open(this.run);
        return { type: "start", at: this.startFrame * o.frameS };
      }
      return null;
    }
    this.speech.push(f);
    this.run = db >= o.thresholdDb - o.releaseDb ? 0 : this.run + 1;
    if (this.run === 0) this.voicedSincePause = true;
    const length = this.speech.length * o.frameS;
    if (length >= o.maxS) return this.finish(true);
    if (!this.held && this.run * o.frameS >= o.silenceS) return this.finish(false);
    const voiced = (this.speech.length - this.run - this.lead) * o.frameS;
    if (this.voicedSincePause && this.run === Math.round(o.pauseS / o.frameS) && voiced >= o.minS) {
      this.voicedSincePause = false;
      return { type: "pause", at: this.frames * o.frameS, audio: this.joined() };
    }
    return null;
  }

  private joined(): Float32Array {
    const audio = new Float32Array(this.speech.reduce((n, f) => n + f.length, 0));
    let k = 0;
    for (const f of this.speech) {
      audio.set(f, k);
      k += f.length;
    }
    return audio;
  }

  private finish(cut: boolean, released = false): VadEvent {
    const o = this.opts;
    this.active = false;
    this.held = false;
    const quiet = cut || released ? 0 : this.run; // the closing silence is not voice
    this.run = 0;
    const at = this.frames * o.frameS;
    const voiced = (this.speech.length - quiet - this.lead) * o.frameS;
    if (voiced < o.minS) {
      this.speech = [];
      return { type: "dropped", at, voicedS: voiced };
    }
    const audio = this.joined();
    this.speech = [];
    return { type: "end", at, audio, cut, voicedS: voiced };
  }
}
