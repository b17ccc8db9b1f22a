// The voice: the microphone into the VAD, push-to-talk (Space or the Talk button, held), room
// calibration, and the pointer sampled every 0.1 s while the voice is active (the paper's rule).

import { Microphone } from "./capture";
import type { Vec3 } from "./frames";
import { PERIOD_S, PointerTrace } from "./sampler";
import { Vad, levelDb, thresholdFor } from "./vad";

export interface VoiceHost {
  listening(): boolean; // whether the menu wants speech now
  pointer(): Vec3 | null;
  status(text: string): void;
  speaking(on: boolean, onsetMs: number | null): void;
  /** The command so far, its voice paused: the server may hear it while the silence goes on, which
   * ends the command in ``closesInS`` unless the voice comes back (0: Talk is held, and ends when let go). */
  paused(audio: Float32Array, trace: PointerTrace, closesInS: number): void;
  /** held: Talk was held (the sentence was addressed to the system), not cut by voice activity alone. */
  command(audio: Float32Array, trace: PointerTrace, cut: boolean, held: boolean): Promise<void>;
}

export class Voice {
  readonly vad = new Vad();
  readonly mic = new Microphone();
  private trace: PointerTrace | null = null;
  private sampling: number | undefined;
  private measuring: Float32Array[] | null = null; // Calibration's 2 s of room noise
  private held = false; // this command was opened by holding Talk

  constructor(private host: VoiceHost) {}

  async ensureMic(): Promise<void> {
    if (this.mic.running) return;
    try {
      // a second caller waits for the first one's start (Microphone.start)
      await this.mic.start((x) => this.onAudio(x));
      this.host.status("listening");
    } catch (e) {
      this.host.status(`no microphone: ${(e as Error).message}`);
    }
  }

  private onAudio(x: Float32Array): void {
    if (this.measuring) {
      this.measuring.push(x);
      return;
    }
    for (const ev of this.vad.feed(x)) {
      if (ev.type === "start") this.started();
      else if (ev.type === "pause") this.paused(ev.audio);
      else if (ev.type === "end") void this.ended(ev.audio, ev.cut);
      else this.stopped("too short to be a command");
    }
  }

  private started(): void {
    if (!this.host.listening()) return;
    const t0 = performance.now() / 1000;
    this.host.speaking(true, t0 * 1000);
    this.host.status("hearing you…");
    this.trace = new PointerTrace(t0);
    this.trace.tick(t0, this.host.pointer());
    window.clearInterval(this.sampling);
    this.sampling = window.setInterval(
      () => this.trace?.tick(performance.now() / 1000, this.host.pointer()),
      (PERIOD_S * 1000) / 2,
    );
  }

  private paused(audio: Float32Array): void {
    const o = this.vad.opts;
    if (this.trace) this.host.paused(audio, this.trace, this.held ? 0 : o.silenceS - o.pauseS);
  }

  private stopped(why: string): void {
    this.held = false;
    window.clearInterval(this.sampling);
    this.host.speaking(false, null);
    this.host.status(why);
  }

  private async ended(audio: Float32Array, cut: boolean): Promise<void> {
    const trace = this.trace,
      held = this.held;
    this.trace = null;
    this.stopped(cut ? "stopped at 8 s" : "listening");
    if (trace) await this.host.command(audio, trace, cut, held);
  }

  /** Push-to-talk: pressed opens a command whatever the level; released ends it. */
  async hold(down: boolean): Promise<void> {
    if (down) {
      await this.ensureMic();
      if (!this.host.listening()) {
        this.host.status("choose Add, Edit, Go or Delete first (B, then A, E, G or D)");
        return;
      }
      this.vad.force();
      if (!this.trace) this.started();
      this.held = true;
    } else {
      const ev = this.vad.flush();
      if (ev?.type === "end") await this.ended(ev.audio, false);
      else if (ev) this.stopped("too short to be a command");
    }
  }

  /** Room noise over 2 s sets the voice threshold (10 dB above it). */
  async calibrate(): Promise<void> {
    await this.ensureMic();
    if (!this.mic.running) return;
    this.host.status("measuring the room for 2 s — stay quiet");
    const chunks: Float32Array[] = [];
    this.measuring = chunks;
    await new Promise((r) => setTimeout(r, 2000));
    this.measuring = null;
    const all = new Float32Array(chunks.reduce((n, c) => n + c.length, 0));
    let k = 0;
    for (const c of chunks) {
      all.set(c, k);
      k += c.length;
    }
    const noise = levelDb(all);
    const threshold = thresholdFor(noise);
    this.vad.setThreshold(threshold);
    this.host.status(`room noise ${noise.toFixed(0)} dBFS: voice threshold ${threshold.toFixed(0)} dBFS`);
  }
}
