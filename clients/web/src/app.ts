// The page: sign-in, the hand menu, voice and pointer, the live scene, history and navigations.

import { Api, ApiError, type ApiEvent, type Beacon, type InteractionAnswer, type Label, type Navigation, type State } from "./api";
import { Microphone } from "./capture";
import type { Vec3 } from "./frames";
import { Menu, type Button } from "./menu";
import { PERIOD_S, PointerTrace } from "./sampler";
import { SceneView } from "./scene";
import { follow } from "./stream";
import { Vad, levelDb, thresholdFor } from "./vad";
import { encodeWav } from "./wav";
import { XrController, arSupported } from "./xr";

const TOKEN_KEY = "mrpos.token";
const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

/** What tests (and curious users, from the console) can read: window.mrpos. */
export interface Hooks {
  ready: boolean;
  speaking: boolean;
  busy: boolean;
  mode: string;
  answers: InteractionAnswer[];
  timings: { endOfSpeech: number; answered: number; drawn: number; outcome: string }[];
  project(p: Vec3): { x: number; y: number };
  drawn(): ReturnType<SceneView["drawn"]>;
  seq: number;
  xr: XrController | null;
  pointer(): Vec3 | null;
  onset: number | null; // performance.now() when the current command's voice began
}

export class App {
  readonly menu = new Menu();
  readonly view: SceneView;
  readonly vad = new Vad();
  readonly mic = new Microphone();
  api: Api;
  private state: State = { seq: 0, labels: [], beacons: [] };
  private labelNames = new Map<string, string>();
  private pointer: Vec3 | null = null;
  private trace: PointerTrace | null = null;
  private sampling: number | undefined;
  private stream: AbortController | null = null;
  private travelAt: number | null = null;
  private refreshTimer: number | undefined;
  private xr: XrController | null = null;
  private measuring: Float32Array[] | null = null; // Calibration's 2 s of room noise
  readonly hooks: Hooks;

  constructor(base = "") {
    this.view = new SceneView($("scene"));
    this.api = new Api(base, "");
    this.hooks = {
      ready: false, speaking: false, busy: false, mode: "off", answers: [], timings: [], seq: 0, xr: null, onset: null,
      project: (p) => this.view.project(p), drawn: () => this.view.drawn(), pointer: () => this.pointer,
    };
    (window as unknown as { mrpos: Hooks }).mrpos = this.hooks;
  }

  async start(): Promise<void> {
    this.bindUi();
    addEventListener("resize", () => this.view.resize());
    this.view.invalidate();
    const fromLink = new URLSearchParams(location.hash.slice(1)).get("token");
    if (fromLink) {
      sessionStorage.setItem(TOKEN_KEY, fromLink);
      history.replaceState(null, "", location.pathname + location.search); // the token leaves the address bar
    }
    const token = sessionStorage.getItem(TOKEN_KEY);
    if (token) await this.signIn(token);
    else this.showSignIn("");
  }

  // --- sign-in ---------------------------------------------------------------------------

  private showSignIn(error: string): void {
    $("signin").hidden = false;
    $("panel").hidden = true;
    $("signin-error").textContent = error;
  }

  async signIn(token: string): Promise<void> {
    this.api.setToken(token);
    try {
      this.state = await this.api.state();
    } catch (e) {
      sessionStorage.removeItem(TOKEN_KEY);
      const err = e as ApiError;
      this.showSignIn(err.status === 401 || err.status === 403
        ? "That token was refused: it is wrong, revoked or expired. Ask for a new one (mrpos token create --role headset)."
        : err.message);
      return;
    }
    sessionStorage.setItem(TOKEN_KEY, token);
    $("signin").hidden = true;
    $("panel").hidden = false;
    this.hooks.ready = true;
    this.draw();
    this.followStream();
    void this.pollRobots();
    void this.refreshHistory();
    void this.refreshNavigations();
    if (await arSupported()) $("enter-ar").hidden = false;
    this.paintMenu();
  }

  private signOut(): void {
    this.stream?.abort();
    sessionStorage.removeItem(TOKEN_KEY);
    this.hooks.ready = false;
    this.showSignIn("");
  }

  // --- the menu ---------------------------------------------------------------------------

  private bindUi(): void {
    $("signin-form").addEventListener("submit", (e) => {
      e.preventDefault();
      void this.signIn(($("token") as HTMLInputElement).value.trim());
    });
    for (const b of document.querySelectorAll<HTMLButtonElement>("#menu button")) {
      b.addEventListener("click", () => void this.press(b.dataset.b as Button));
    }
    $("undo").addEventListener("click", () => void this.undo());
    $("calibrate").addEventListener("click", () => void this.calibrate());
    $("signout").addEventListener("click", () => this.signOut());
    $("live").addEventListener("click", () => void this.travel(null));
    $("travel").addEventListener("input", (e) => void this.travel(Number((e.target as HTMLInputElement).value)));
    $("enter-ar").addEventListener("click", () => void this.enterAr());
    const talk = $("talk");
    talk.addEventListener("pointerdown", () => void this.pushToTalk(true));
    talk.addEventListener("pointerup", () => void this.pushToTalk(false));
    const canvas = this.view.canvas;
    canvas.addEventListener("pointermove", (e) => this.movePointer(this.view.floorAt(e.clientX, e.clientY)));
    canvas.addEventListener("pointerleave", () => this.movePointer(null));
    const keys: Record<string, Button> = { b: "Beacon", Escape: "Back", o: "Off", a: "Add", e: "Edit", g: "Go", d: "Delete" };
    addEventListener("keydown", (e) => {
      if ((e.target as HTMLElement).tagName === "INPUT") return;
      if (e.key === " ") { e.preventDefault(); if (!e.repeat) void this.pushToTalk(true); return; }
      if (e.key === "u") { void this.undo(); return; }
      if (e.key === "c") { void this.calibrate(); return; }
      const b = keys[e.key];
      if (b) void this.press(b);
    });
    addEventListener("keyup", (e) => { if (e.key === " ") void this.pushToTalk(false); });
  }

  async press(b: Button): Promise<void> {
    this.menu.press(b);
    this.paintMenu();
    if (this.menu.listening) await this.ensureMic();
  }

  private paintMenu(): void {
    const offered = new Set(this.menu.buttons);
    for (const b of document.querySelectorAll<HTMLButtonElement>("#menu button")) {
      const name = b.dataset.b as Button;
      b.disabled = this.menu.busy || !offered.has(name);
      const active = (name === "Add" && this.menu.mode === "add") || (name === "Edit" && ["take", "place"].includes(this.menu.mode))
        || (name === "Go" && this.menu.mode === "go") || (name === "Delete" && this.menu.mode === "delete");
      b.setAttribute("aria-pressed", String(active));
    }
    $("undo").toggleAttribute("disabled", this.menu.busy);
    $("mode").textContent = this.menu.label;
    this.hooks.mode = this.menu.mode;
    this.hooks.busy = this.menu.busy;
    if (this.menu.mode !== "add" && this.menu.mode !== "place") this.view.showCandidate(null);
  }

  // --- voice and pointer ------------------------------------------------------------------

  private async ensureMic(): Promise<void> {
    if (this.mic.running) return;
    try {
      await this.mic.start((x) => this.onAudio(x));
      $("voice").textContent = "listening";
    } catch (e) {
      $("voice").textContent = `no microphone: ${(e as Error).message}`;
    }
  }

  private onAudio(x: Float32Array): void {
    if (this.measuring) { this.measuring.push(x); return; }
    for (const ev of this.vad.feed(x)) {
      if (ev.type === "start") this.voiceStarted();
      else if (ev.type === "end") void this.voiceEnded(ev.audio, ev.cut);
      else this.voiceStopped("too short to be a command");
    }
  }

  private voiceStarted(): void {
    if (!this.menu.listening) return;
    this.hooks.speaking = true;
    $("voice").textContent = "hearing you…";
    $("voice").classList.add("speaking");
    const t0 = performance.now() / 1000;
    this.hooks.onset = t0 * 1000;
    this.trace = new PointerTrace(t0);
    this.trace.tick(t0, this.pointer);
    this.sampling = window.setInterval(() => this.trace?.tick(performance.now() / 1000, this.pointer), (PERIOD_S * 1000) / 2);
  }

  private voiceStopped(why: string): void {
    window.clearInterval(this.sampling);
    this.hooks.speaking = false;
    $("voice").classList.remove("speaking");
    $("voice").textContent = why;
  }

  private async voiceEnded(audio: Float32Array, cut: boolean): Promise<void> {
    const trace = this.trace;
    this.trace = null;
    this.voiceStopped(cut ? "stopped at 8 s" : "listening");
    const request = this.menu.request();
    if (!trace || !request || this.menu.busy) return;
    const endOfSpeech = performance.now();
    this.menu.sent();
    this.paintMenu();
    $("answer").innerHTML = "<em>working…</em>";
    let answer: InteractionAnswer | null = null;
    try {
      answer = await this.api.interact(encodeWav(audio), { ...request, pointer: trace.samples }, crypto.randomUUID());
    } catch (e) {
      this.showError(e as Error);
    }
    const answered = performance.now();
    this.menu.answered(answer);
    this.paintMenu();
    if (!answer) return;
    this.hooks.answers.push(answer);
    this.showAnswer(answer);
    if (answer.outcome === "created" || answer.outcome === "moved") {
      this.mergeBeacons(answer.beacons);
    }
    if (answer.outcome === "selected") this.view.select(answer.beacons[0]?.id ?? null);
    if (answer.outcome === "moved" || answer.outcome === "deleted") this.view.select(null);
    this.hooks.timings.push({ endOfSpeech, answered, drawn: performance.now(), outcome: answer.outcome });
  }

  async pushToTalk(down: boolean): Promise<void> {
    if (down) {
      await this.ensureMic();
      if (!this.vad.speaking) { this.vad.force(); this.voiceStarted(); }
    } else {
      const ev = this.vad.flush();
      if (ev?.type === "end") await this.voiceEnded(ev.audio, false);
      else if (ev) this.voiceStopped("too short to be a command");
    }
  }

  movePointer(at: Vec3 | null): void {
    this.pointer = at;
    if (at && (this.menu.mode === "add" || this.menu.mode === "place")) {
      this.view.showCandidate(at);
    } else {
      this.view.showCandidate(null);
    }
  }

  /** Room noise over 2 s sets the voice threshold (10 dB above it). */
  async calibrate(): Promise<void> {
    await this.ensureMic();
    if (!this.mic.running) return;
    $("voice").textContent = "measuring the room for 2 s — stay quiet";
    const chunks: Float32Array[] = [];
    this.measuring = chunks;
    await new Promise((r) => setTimeout(r, 2000));
    this.measuring = null;
    const all = new Float32Array(chunks.reduce((n, c) => n + c.length, 0));
    let k = 0;
    for (const c of chunks) { all.set(c, k); k += c.length; }
    const noise = levelDb(all);
    const threshold = thresholdFor(noise);
    this.vad.setThreshold(threshold);
    $("voice").textContent = `room noise ${noise.toFixed(0)} dBFS: voice threshold ${threshold.toFixed(0)} dBFS`;
  }

  // --- answers and errors -------------------------------------------------------------------

  private showAnswer(a: InteractionAnswer): void {
    const box = $("answer");
    box.replaceChildren();
    const head = document.createElement("div");
    head.className = `outcome ${a.outcome}`;
    head.textContent = `${a.outcome}${a.labels.length ? `: ${a.labels.join(", ")}` : ""}`;
    const heard = document.createElement("div");
    heard.textContent = `heard “${a.transcript}” (${Math.round((a.timing.total_s ?? 0) * 1000)} ms)`;
    box.append(head, heard);
    if (a.reason) {
      const why = document.createElement("div");
      why.className = "reason";
      why.textContent = a.reason;
      box.append(why);
    }
    if (a.notes.length) { // how the speech was read: names dropped as talk, rescored, the second model
      const notes = document.createElement("ul");
      notes.className = "notes";
      for (const n of a.notes) {
        const li = document.createElement("li");
        li.textContent = n;
        notes.append(li);
      }
      box.append(notes);
    }
  }

  private showError(e: Error): void {
    const box = $("answer");
    box.replaceChildren();
    const d = document.createElement("div");
    d.className = "error";
    d.textContent = e.message;
    box.append(d);
    if (e instanceof ApiError && e.status === 401) this.signOut();
  }

  private async undo(): Promise<void> {
    if (this.menu.busy) return;
    try {
      const r = await this.api.undoLatest();
      $("answer").textContent = r.undone.length ? `undone: event${r.undone.length > 1 ? "s" : ""} ${r.undone.join(", ")}` : "nothing to undo";
    } catch (e) {
      this.showError(e as Error);
    }
  }

  // --- the live scene ----------------------------------------------------------------------

  private draw(): void {
    this.labelNames = new Map(this.state.labels.map((l: Label) => [l.id, l.name]));
    this.view.setLabels(this.state.labels);
    this.view.setBeacons(this.state.beacons, this.labelNames);
    this.hooks.seq = this.state.seq;
  }

  private mergeBeacons(beacons: Beacon[]): void {
    if (this.travelAt !== null) return;
    const byId = new Map(this.state.beacons.map((b) => [b.id, b]));
    for (const b of beacons) byId.set(b.id, b);
    this.state = { ...this.state, beacons: [...byId.values()] };
    this.draw();
  }

  private followStream(): void {
    this.stream?.abort();
    this.stream = new AbortController();
    void follow(this.api, {
      after: this.state.seq,
      signal: this.stream.signal,
      onEvent: (e) => this.onEvent(e),
      onStatus: (ok, why) => {
        $("conn").textContent = ok ? "live" : `reconnecting: ${why ?? ""}`;
        if (why?.includes("refused")) this.signOut();
      },
    });
  }

  private onEvent(e: ApiEvent): void {
    this.hooks.seq = Math.max(this.hooks.seq, e.seq);
    ($("travel") as HTMLInputElement).max = String(e.seq);
    if (e.type.startsWith("Navigation")) void this.refreshNavigations();
    this.addHistory(e);
    if (this.travelAt !== null) return;
    // coalesce bursts (an Add of three beacons is three events) into one state read
    window.clearTimeout(this.refreshTimer);
    this.refreshTimer = window.setTimeout(() => void this.refresh(), 15);
  }

  private async refresh(): Promise<void> {
    try {
      const s = await this.api.state();
      if (this.travelAt === null) { this.state = s; this.draw(); }
    } catch (e) {
      $("conn").textContent = (e as Error).message;
    }
  }

  private async pollRobots(): Promise<void> {
    while (this.hooks.ready) {
      try { this.view.setRobots(await this.api.robots()); } catch { /* the next poll tries again */ }
      await new Promise((r) => setTimeout(r, 200));
    }
  }

  // --- history, time travel, navigations -----------------------------------------------------

  private async refreshHistory(): Promise<void> {
    const page = await this.api.events(Math.max(0, this.state.seq - 50), 50);
    ($("travel") as HTMLInputElement).max = String(page.head);
    ($("travel") as HTMLInputElement).value = String(page.head);
    $("history").replaceChildren();
    for (const e of page.events) this.addHistory(e);
  }

  private addHistory(e: ApiEvent): void {
    const li = document.createElement("li");
    li.value = e.seq;
    const when = (e.metadata.recorded_at ?? "").slice(11, 19);
    li.textContent = `${when} ${e.metadata.actor ?? "?"}: ${e.type} `;
    const undo = document.createElement("button");
    undo.textContent = "Undo";
    undo.setAttribute("aria-label", `Undo event ${e.seq}`);
    undo.addEventListener("click", async () => {
      try { await this.api.undoEvent(e.seq); } catch (err) { this.showError(err as Error); }
    });
    li.append(undo);
    $("history").prepend(li);
  }

  private async travel(at: number | null): Promise<void> {
    this.travelAt = at;
    $("travel-at").textContent = at === null ? "now" : String(at);
    try {
      this.state = await this.api.state(at ?? undefined);
      if (at === null) ($("travel") as HTMLInputElement).value = String(this.state.seq);
      this.draw();
    } catch (e) {
      this.showError(e as Error);
    }
  }

  private async refreshNavigations(): Promise<void> {
    let navs: Navigation[];
    try { navs = await this.api.navigations(); } catch { return; }
    const list = $("navs");
    list.replaceChildren();
    for (const n of navs.slice(-10).reverse()) {
      const li = document.createElement("li");
      const beacon = this.state.beacons.find((b) => b.id === n.beacon_id);
      const to = beacon?.label_id ? `beacon facing ${this.labelNames.get(beacon.label_id) ?? "?"}` : `beacon ${n.beacon_id.slice(0, 8)}`;
      const left = n.feedback?.distance_remaining_m !== undefined ? `, ${n.feedback.distance_remaining_m.toFixed(1)} m to go` : "";
      li.textContent = `${n.robot_id ?? "robot"} → ${to}: ${n.status}${n.status === "active" ? left : ""} `;
      if (!["succeeded", "failed", "canceled", "rejected", "sent"].includes(n.status) && !n.cancel_requested) {
        const b = document.createElement("button");
        b.textContent = "Cancel";
        b.addEventListener("click", () => void this.api.cancel(n.id).catch((e) => this.showError(e)));
        li.append(b);
      }
      list.append(li);
    }
  }

  // --- WebXR ---------------------------------------------------------------------------------

  private async enterAr(): Promise<void> {
    await this.ensureMic();
    this.xr = new XrController(this.view, {
      onPointer: (at) => this.movePointer(at),
      onPress: (down) => void this.pushToTalk(down),
      onNextMode: () => {
        const order: Button[] = ["Add", "Edit", "Go", "Delete", "Off"];
        const current = { add: "Add", take: "Edit", place: "Edit", go: "Go", delete: "Delete" }[this.menu.mode as string];
        if (this.menu.mode === "off") this.menu.press("Beacon");
        else if (this.menu.mode !== "menu") this.menu.press("Back");
        void this.press(order[(order.indexOf(current as Button) + 1) % order.length]);
      },
      onStep: (_step, note) => { $("voice").textContent = note; },
      onEnd: () => { this.view.placeTarget({ x: 0, y: 0, z: 0 }, 0); this.view.resize(); },
    }, $("overlay"));
    this.hooks.xr = this.xr;
    try {
      await this.xr.enter();
    } catch (e) {
      this.showError(e as Error);
    }
  }
}
