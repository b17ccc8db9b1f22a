// The microphone through an AudioWorklet, resampled to 16 kHz, into the VAD.

import { RATE, StreamResampler } from "./wav";

export class Microphone {
  private ctx: AudioContext | null = null;
  private stream: MediaStream | null = null;
  private starting: Promise<void> | null = null;
  rate = RATE;

  /** Starts capture; ``onAudio`` receives 16 kHz mono blocks. Needs a user gesture first. A second
   * call while the first is still waiting for the microphone waits for that one: two captures would
   * feed the VAD every block twice. */
  start(onAudio: (x: Float32Array) => void): Promise<void> {
    this.starting ??= this.open(onAudio).catch((e) => {
      this.starting = null;
      throw e;
    });
    return this.starting;
  }

  private async open(onAudio: (x: Float32Array) => void): Promise<void> {
    this.stream = await navigator.mediaDevices.getUserMedia({
      // whisper wants the room as it is; the browser's processing smears short commands
      audio: { channelCount: 1, echoCancellation: false, noiseSuppression: false, autoGainControl: false },
    });
    const ctx = new AudioContext();
    this.ctx = ctx;
    this.rate = ctx.sampleRate;
    await ctx.audioWorklet.addModule(new URL("capture-worklet.js", document.baseURI).href);
    const source = ctx.createMediaStreamSource(this.stream);
    const node = new AudioWorkletNode(ctx, "mrpos-capture");
    const resampler = new StreamResampler(ctx.sampleRate, RATE);
    node.port.onmessage = (e: MessageEvent<Float32Array>) => onAudio(resampler.push(e.data));
    source.connect(node);
    // the graph must reach a destination for the worklet to run; a muted gain keeps it silent
    const mute = ctx.createGain();
    mute.gain.value = 0;
    node.connect(mute).connect(ctx.destination);
    if (ctx.state === "suspended") await ctx.resume();
  }

  get running(): boolean {
    return this.ctx !== null;
  }

  stop(): void {
    this.stream?.getTracks().forEach((t) => t.stop());
    void this.ctx?.close();
    this.ctx = null;
    this.stream = null;
    this.starting = null;
  }
}
