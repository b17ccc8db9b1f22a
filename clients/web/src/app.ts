// The page's composition: sign-in, the hand menu, the pointer (mouse, touch or arrow keys), the
// live scene; voice, answers, history and navigations each live in a module of their own.

import {
  Api,
  ApiError,
  type ApiEvent,
  type Beacon,
  type InteractionAnswer,
  type Label,
  type Navigation,
  type Robot,
  type State,
} from "./api";
import { AnswerBox } from "./answers";
import { IDENTITY, yawDeg, type RosTransform, type Vec3 } from "./frames";
import { HistoryPanel } from "./history";
import { FleetPanel } from "./fleet";
import { Inspector, inspect, type Action, type Picked } from "./inspector";
import { Menu, type Button } from "./menu";
import { DONE, NavigationsPanel } from "./navigations";
import { sessionToken } from "./link";
import { PromptPanel } from "./prompt";
import { StagePanel } from "./stage";
import { HandPlacement, beaconNear, preview } from "./hand";
import type { PointerTrace } from "./sampler";
import { decodeCells } from "./robotmap";
import { ROUTE_DRIVEN, ROUTE_PLANNED, SceneView } from "./scene";
import { follow } from "./stream";
import { Voice } from "./voice";
import { encodeWav } from "./wav";
import { XrController, arSupported } from "./xr";

const TOKEN_KEY = "mrpos.token";
const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const CLICK_PX = 6; // a press that moves less than this is a click (pick, point), more is a camera drag
const STEP_M = 0.1,
  FINE_STEP_M = 0.02; // arrow keys move the floor cursor; Shift for fine steps
const ARROWS: Record<string, [number, number]> = {
  ArrowLeft: [-1, 0],
  ArrowRight: [1, 0],
  ArrowUp: [0, 1],
  ArrowDown: [0, -1],
};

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
  tags(): ReturnType<SceneView["tagRects"]>;
  maps: Record<string, { digest: string; cells: number; arrived: number; drawn: number }>; // performance.now() ms
  pathPoints(robotId: string): number;
  candidate(): boolean; // whether the preview beacon is shown
  asked(): number; // beacons an asked answer shows, until it is answered
  camera(): Vec3;
  renderStats(): ReturnType<SceneView["renderStats"]>;
}

/** The modes whose spoken keyword acts on one beacon (the pointed or picked one). */
const ACTS_ON_BEACON = new Set(["take", "go", "delete"]);

export class App {
  readonly menu = new Menu();
  readonly view: SceneView;
  readonly voice: Voice;
  api: Api;
  private state: State = { log: "", seq: 0, labels: [], beacons: [] };
  private labelNames = new Map<string, string>();
  private pointer: Vec3 | null = null;
  /** A spot clicked (or tapped, or reached with the arrow keys): hovering does not move it until a command is sent. */
  private pinned = false;
  private stream: AbortController | null = null;
  private refreshTimer: number | undefined;
  private xr: XrController | null = null;
  private answer: AnswerBox;
  private askedTimer: number | undefined;
  private history: HistoryPanel;
  private navigations: NavigationsPanel;
  private fleet: FleetPanel;
  private stage: StagePanel;
  private prompts: PromptPanel;
  private hand = new HandPlacement();
  private inspector = new Inspector($("inspector"));
  private picked: Picked | null = null;
  // a beacon picked with Tab is what a spoken Take, Go or Delete is for: a keyboard user points with it
  private pickedByKeyboard = false;
  private xrSelecting = false; // the trigger press being held selected a beacon (manual, in AR)
  private robots: Robot[] = [];
  readonly hooks: Hooks;

  constructor(base = "") {
    this.view = new SceneView($("scene"));
    this.api = new Api(base, "");
    this.answer = new AnswerBox(
      $("answer"),
      () => this.signOut(),
      (id, yes) => void this.answerQuestion(id, yes),
    );
    this.history = new HistoryPanel({
      api: this.api,
      state: () => this.state,
      labelNames: () => this.labelNames,
      say: (t) => this.answer.say(t),
      fail: (e) => this.answer.error(e),
      show: (s) => {
        this.state = s;
        this.draw();
      },
    });
    this.stage = new StagePanel(
      this.api,
      (t) => this.answer.say(t),
      (condition) => {
        this.menu.setCondition(condition);
        this.paintMenu();
      },
    );
    this.prompts = new PromptPanel(
      this.api,
      (t) => this.answer.say(t),
      (e) => this.answer.error(e),
      () => {
        if (this.prompts.calibrating) void this.voice.ensureMic(); // the calibration listens in any mode
      },
    );
    this.navigations = new NavigationsPanel(
      $("navs"),
      this.api,
      (e) => this.answer.error(e),
      (navs) => this.drawRoutes(navs),
    );
    this.fleet = new FleetPanel($("go-robot"), $("route-stops"), $("route-drive"), {
      api: this.api,
      state: () => this.state,
      labelNames: () => this.labelNames,
      say: (t) => this.answer.say(t),
      fail: (e) => this.answer.error(e),
      drawRoute: (ids) => {
        const at = new Map(this.state.beacons.map((b) => [b.id, b.position]));
        this.view.showRoute(
          "builder",
          ids.flatMap((id) => at.get(id) ?? []),
          ROUTE_PLANNED,
        );
      },
    });
    this.voice = new Voice({
      // while a sheet or the instructions show, what is said is to the experimenter, not a command
      listening: () => (this.menu.listening && !this.prompts.open) || this.prompts.calibrating,
      pointer: () => this.pointer,
      status: (t) => {
        $("voice").textContent = t;
      },
      speaking: (on, onset) => {
        this.hooks.speaking = on;
        if (onset !== null) this.hooks.onset = onset;
        $("voice").classList.toggle("speaking", on);
      },
      command: (audio, trace, _cut, held) => this.send(audio, trace, held),
    });
    this.hooks = {
      ready: false,
      speaking: false,
      busy: false,
      mode: "off",
      answers: [],
      timings: [],
      seq: 0,
      xr: null,
      onset: null,
      project: (p) => this.view.project(p),
      drawn: () => this.view.drawn(),
      pointer: () => this.pointer,
      tags: () => this.view.tagRects(),
      candidate: () => this.view.candidateShown,
      maps: {},
      asked: () => this.view.askedShown,
      pathPoints: (id) => this.view.maps.pathPoints(id),
      camera: () => ({ ...this.view.camera.position }),
      renderStats: () => this.view.renderStats(),
    };
    (window as unknown as { mrpos: Hooks }).mrpos = this.hooks;
  }

  async start(): Promise<void> {
    const token = sessionToken(TOKEN_KEY);
    // the room is asked for before the menu is wired: its answer travels while the page sets up
    const signingIn = token ? this.signIn(token) : null;
    this.bindUi();
    addEventListener("resize", () => this.view.resize());
    if (signingIn) await signingIn;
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
      this.showSignIn(
        err.status === 401 || err.status === 403
          ? "That token was refused: it is wrong, revoked or expired. Ask for a new one (mrpos token create --role headset)."
          : err.message,
      );
      return;
    }
    sessionStorage.setItem(TOKEN_KEY, token);
    $("signin").hidden = true;
    $("panel").hidden = false;
    this.draw();
    this.view.show();
    this.hooks.ready = true;
    performance.mark("mrpos:ready"); // signed in and the room drawn: what page load is timed to
    this.followStream();
    void this.pollRobots();
    void this.history.load(this.state.seq);
    void this.navigations.refresh(this.state, this.labelNames);
    void this.stage.refresh();
    void this.prompts.refresh();
    void this.api
      .me()
      .then((me) => {
        $("study-link").hidden = me.role !== "admin";
      })
      .catch(() => {});
    if (await arSupported()) $("enter-ar").hidden = false;
    this.paintMenu();
  }

  private signOut(): void {
    this.stream?.abort();
    sessionStorage.removeItem(TOKEN_KEY);
    this.hooks.ready = false;
    $("study-link").hidden = true; // the next token may not be an experimenter's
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
    $("calibrate").addEventListener("click", () => void this.voice.calibrate());
    $("signout").addEventListener("click", () => this.signOut());
    $("enter-ar").addEventListener("click", () => void this.enterAr());
    $("sheet-toggle").addEventListener("click", () => this.toggleSheet());
    // Talk is held like a walkie-talkie button; the pointer stays where it last rested on the floor
    const talk = $("talk");
    talk.addEventListener("pointerdown", (e) => {
      talk.setPointerCapture(e.pointerId);
      void this.voice.hold(true);
    });
    for (const up of ["pointerup", "pointercancel"]) talk.addEventListener(up, () => void this.voice.hold(false));
    $("route-all").addEventListener("click", () => this.fleet.addAll());
    $("go-robot").addEventListener("change", () => this.showPicked()); // the inspector's Go names the choice
    $("route-clear").addEventListener("click", () => this.fleet.clear());
    $("top-view").addEventListener("click", () => this.view.topView());
    $("reset-view").addEventListener("click", () => this.view.resetView());
    const layers = () =>
      this.view.showLayers(($("layer-map") as HTMLInputElement).checked, ($("layer-path") as HTMLInputElement).checked);
    $("layer-map").addEventListener("change", layers);
    $("layer-path").addEventListener("change", layers);
    const canvas = this.view.canvas;
    // hovering points; a drag moves the camera (OrbitControls) and leaves the pointer where it was;
    // a click (or a tap on a phone) picks what is under it, or points at the floor there
    let down: { x: number; y: number } | null = null;
    canvas.addEventListener("pointermove", (e) => {
      if (!e.buttons && e.pointerType === "mouse" && !this.pinned)
        this.movePointer(this.view.floorAt(e.clientX, e.clientY));
    });
    canvas.addEventListener("pointerdown", (e) => {
      down = { x: e.clientX, y: e.clientY };
      if (this.menu.mode === "hand") this.handPress(e.clientX, e.clientY);
    });
    canvas.addEventListener("pointerup", (e) => {
      if (this.menu.mode === "hand") {
        down = null;
        void this.handAim(this.view.floorAt(e.clientX, e.clientY));
        return;
      }
      if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > CLICK_PX) return;
      down = null;
      // pointing comes first: the spot is pinned even on a beacon or the robot, which is also inspected
      this.pin(this.view.floorAt(e.clientX, e.clientY));
      const hit = this.view.pick(e.clientX, e.clientY);
      if (hit) this.pick(hit);
    });
    canvas.addEventListener("keydown", (e) => {
      if (e.key === "Tab" && this.tabPick(e.shiftKey ? -1 : 1)) e.preventDefault();
    });
    const keys: Record<string, Button> = {
      b: "Beacon",
      Escape: "Back",
      o: "Off",
      a: "Add",
      e: "Edit",
      g: "Go",
      d: "Delete",
      p: "Place",
    };
    addEventListener("keydown", (e) => {
      const target = e.target as HTMLElement;
      if (["INPUT", "TEXTAREA", "SELECT"].includes(target.tagName)) return;
      // a button reached with the keyboard is pressed by Space and Enter, as everywhere else
      const focusedControl =
        (target.tagName === "BUTTON" || target.tagName === "SUMMARY") &&
        target.id !== "talk" &&
        target.matches(":focus-visible");
      if (e.key === " ") {
        if (focusedControl) return;
        e.preventDefault();
        if (!e.repeat) void this.voice.hold(true);
        return;
      }
      if (e.key in ARROWS && !e.altKey && !e.ctrlKey && !e.metaKey) {
        e.preventDefault();
        this.stepPointer(ARROWS[e.key], e.shiftKey ? FINE_STEP_M : STEP_M);
        return;
      }
      if (e.ctrlKey || e.metaKey || e.altKey) return;
      if (e.key === "Enter" && this.menu.mode === "hand" && target === canvas) {
        this.handKey();
        return;
      }
      if (e.key === "u") {
        void this.undo();
        return;
      }
      if (e.key === "c") {
        void this.voice.calibrate();
        return;
      }
      const b = keys[e.key];
      if (b) void this.press(b);
    });
    addEventListener("keyup", (e) => {
      if (e.key === " ") void this.voice.hold(false);
    });
  }

  async press(b: Button): Promise<void> {
    this.menu.press(b);
    this.paintMenu();
    if (this.menu.mode === "add" || this.menu.mode === "place") {
      // the preview shows at once where a command would land, before the mouse has moved
      if (!this.pointer) this.movePointer(this.view.floorAt(innerWidth / 2, innerHeight / 2));
      else this.movePointer(this.pointer);
    }
    if (this.menu.listening) await this.voice.ensureMic();
  }

  private paintMenu(): void {
    const offered = new Set(this.menu.buttons);
    for (const b of document.querySelectorAll<HTMLButtonElement>("#menu button")) {
      const name = b.dataset.b as Button;
      const active =
        (name === "Add" && this.menu.mode === "add") ||
        (name === "Edit" && ["take", "place"].includes(this.menu.mode)) ||
        (name === "Go" && this.menu.mode === "go") ||
        (name === "Delete" && this.menu.mode === "delete") ||
        (name === "Place" && this.menu.mode === "hand");
      b.setAttribute("aria-pressed", String(active));
      b.disabled = this.menu.busy || (!offered.has(name) && !active);
      b.hidden = !offered.has(name) && !active; // only what can be pressed now, and the mode one is in
    }
    $("undo").toggleAttribute("disabled", this.menu.busy);
    $("mode").textContent = this.menu.label;
    this.hooks.mode = this.menu.mode;
    this.hooks.busy = this.menu.busy;
    if (this.menu.mode !== "add" && this.menu.mode !== "place") this.view.showCandidate(null);
    // a manual trial uses no speech: the microphone's controls are not offered
    const spoken = this.menu.condition !== "manual";
    for (const id of ["talk", "calibrate", "talk-hint"]) $(id).hidden = !spoken;
    // placing by hand is a press and a drag on the floor: the camera holds still meanwhile
    this.view.controls.enabled = this.menu.mode !== "hand";
    if (this.menu.mode !== "hand") this.hand.cancel();
  }

  // --- placing by hand (the study's manual condition) ----------------------------------------

  private handPress(x: number, y: number): void {
    const at = this.view.floorAt(x, y);
    if (!at) return;
    if (this.hand.pending) return; // the heading is awaited: this press sets it on release
    const hit = this.view.pick(x, y);
    if (hit?.kind === "beacon" && !this.hand.taken) {
      this.hand.take(hit.id);
      this.answer.say("took the beacon: press where it should stand and drag toward where it faces");
      return;
    }
    this.hand.press(at);
    this.movePointer(at);
  }

  /** The controller's trigger (or a pinch) in the manual condition, at the ray's floor point: a
   * press on a beacon selects it, a press elsewhere is where it stands; the drag turns it; the
   * release confirms (placed, or the selected beacon moved there). */
  private async xrHand(down: boolean): Promise<void> {
    const at = this.pointer;
    if (down) {
      this.xrSelecting = false;
      if (!at || this.hand.pending) return;
      const near = this.hand.taken ? null : beaconNear(this.state.beacons, at);
      if (near) {
        this.hand.take(near.id);
        this.xrSelecting = true; // this press selected: its release confirms nothing
        this.view.highlight({ kind: "beacon", id: near.id });
        this.answer.say("took the beacon: press where it should stand, drag toward where it faces, release");
        return;
      }
      this.hand.press(at);
      return;
    }
    if (this.xrSelecting) {
      this.xrSelecting = false;
      return;
    }
    await this.handAim(at);
    this.view.showCandidate(null);
  }

  /** Enter on the scene: the first places at the cursor, the second faces the cursor. */
  private handKey(): void {
    if (!this.pointer) return;
    if (!this.hand.pending) {
      this.hand.press(this.pointer);
      this.answer.say("now move the cursor to where it faces and press Enter");
      return;
    }
    void this.handAim(this.pointer);
  }

  private async handAim(to: Vec3 | null): Promise<void> {
    if (!to) return;
    const placed = this.hand.aim(to);
    if (!placed) {
      if (this.hand.pending) this.answer.say("now point where it faces (click there, or drag from the spot)");
      return;
    }
    try {
      const b = placed.beaconId
        ? await this.api.moveBeacon(placed.beaconId, placed.position, placed.rotation, placed.seconds)
        : await this.api.placeBeacon(placed.position, placed.rotation, placed.seconds);
      this.history.changed();
      this.answer.say(
        `${placed.beaconId ? "moved" : "placed"} a beacon at (${b.position.x.toFixed(2)}, ${b.position.z.toFixed(2)}) facing ${yawDeg(b.rotation).toFixed(0)}°`,
      );
    } catch (e) {
      this.answer.error(e as Error);
    }
  }

  private toggleSheet(): void {
    const open = $("panel").classList.toggle("collapsed") === false;
    $("sheet-toggle").setAttribute("aria-expanded", String(open));
    $("sheet-toggle").textContent = open ? "Hide menu" : "Show menu";
  }

  // --- the inspector -------------------------------------------------------------------------

  private pick(p: Picked | null, byKeyboard = false): void {
    this.picked = p;
    this.pickedByKeyboard = byKeyboard && p !== null;
    this.view.highlight(p);
    this.showPicked();
  }

  private showPicked(): void {
    const p = this.picked;
    this.inspector.show(p ? inspect(p, this.state, this.robots, this.mapFromTarget()) : null, p ? this.actions(p) : []);
  }

  /** A beacon can be sent to (the robot chosen under "Go sends") or added to the route. */
  private actions(p: Picked): Action[] {
    if (p.kind !== "beacon") return [];
    return [
      { label: `Go: ${this.fleet.robotId ?? "nearest free robot"}`, run: () => void this.fleet.go(p.id) },
      { label: "Add to route", run: () => this.fleet.add(p.id) },
    ];
  }

  /** Tab on the focused scene goes through places, beacons and robots, then on out of the scene;
   * in Take, Go and Delete, through the beacons alone (what those modes act on). */
  private tabPick(step: 1 | -1): boolean {
    const beacons = this.state.beacons.map((b) => ({ kind: "beacon" as const, id: b.id }));
    const all: Picked[] = ACTS_ON_BEACON.has(this.menu.mode)
      ? beacons
      : [
          ...this.state.labels.map((l) => ({ kind: "label" as const, id: l.id })),
          ...beacons,
          ...this.robots.map((r) => ({ kind: "robot" as const, id: r.robot_id })),
        ];
    const picked = this.picked;
    const at = picked ? all.findIndex((p) => p.kind === picked.kind && p.id === picked.id) : -1;
    const next = at === -1 ? (step > 0 ? 0 : all.length - 1) : at + step;
    if (next < 0 || next >= all.length) {
      this.pick(null);
      return false;
    }
    this.pick(all[next], true);
    return true;
  }

  // --- pointer and commands -----------------------------------------------------------------

  private pin(at: Vec3 | null): void {
    if (!at) return;
    this.pinned = true;
    this.movePointer(at);
  }

  movePointer(at: Vec3 | null): void {
    if (!at) return; // off the floor (the sky, the panel): the pointer stays where it last rested
    this.pointer = at;
    this.view.showCursor(at);
    if (this.menu.mode === "hand") {
      // the beacon being placed by hand turns with the drag
      const turning = preview(this.hand.pending, at);
      this.view.showCandidate(turning?.position ?? null, turning?.rotation);
      return;
    }
    this.view.showCandidate(this.menu.mode === "add" || this.menu.mode === "place" ? at : null);
  }

  private stepPointer([dx, dz]: [number, number], step: number): void {
    // screen-relative: "up" moves away from the camera along the floor
    const from = this.pointer ?? this.view.floorAt(innerWidth / 2, innerHeight / 2) ?? { x: 0, y: 0, z: 0 };
    const { right, forward } = this.view.floorAxes();
    const x = from.x + step * (dx * right.x + dz * forward.x),
      z = from.z + step * (dx * right.z + dz * forward.z);
    this.pin({ x: Math.round(x * 1000) / 1000, y: 0, z: Math.round(z * 1000) / 1000 });
  }

  private async send(audio: Float32Array, trace: PointerTrace, held: boolean): Promise<void> {
    if (this.prompts.calibrating) {
      await this.calibrationSaid(audio);
      return;
    }
    const request = this.menu.request();
    if (!request || this.menu.busy) return;
    const endOfSpeech = performance.now();
    this.pinned = false; // the pin served this command; hovering points again
    this.menu.sent();
    this.paintMenu();
    this.answer.working();
    let answer: InteractionAnswer | null = null;
    try {
      const robot = request.mode === "go" && this.fleet.robotId ? { robot_id: this.fleet.robotId } : {};
      const tabbed = this.pickedByKeyboard && this.picked?.kind === "beacon" && ACTS_ON_BEACON.has(this.menu.mode);
      if (tabbed && this.picked && !request.beacon_id) request.beacon_id = this.picked.id;
      const capture = held ? "hold" : "listening";
      answer = await this.api.interact(
        encodeWav(audio),
        { ...request, ...robot, capture, dry_run: false, pointer: trace.samples },
        crypto.randomUUID(),
      );
    } catch (e) {
      this.answer.error(e as Error);
    }
    const answered = performance.now();
    this.menu.answered(answer);
    this.paintMenu();
    if (!answer) return;
    this.shown(answer);
    // drawn once the frame showing the answer is rendered: the scene draws at the next animation
    // frame, whose callbacks run in the order asked, the scene's first
    const outcome = answer.outcome;
    requestAnimationFrame(() => this.hooks.timings.push({ endOfSpeech, answered, drawn: performance.now(), outcome }));
  }

  /** A calibration sentence: what the recogniser heard of it, shown; nothing is made or recorded. */
  private async calibrationSaid(audio: Float32Array): Promise<void> {
    try {
      this.prompts.heard((await this.api.stt(encodeWav(audio))).text.trim());
    } catch (e) {
      this.answer.error(e as Error);
    }
  }

  /** An answer, spoken or pressed, in the answer box and the scene. */
  private shown(answer: InteractionAnswer): void {
    this.hooks.answers.push(answer);
    this.answer.show(answer);
    window.clearTimeout(this.askedTimer);
    this.view.showAsked(answer.question ? answer.candidates : []);
    if (answer.question) {
      // dropped by the server when it expires: drawn no longer than that
      this.askedTimer = window.setTimeout(() => this.view.showAsked([]), answer.question.expires_in_s * 1000);
    }
    if (["created", "moved", "deleted"].includes(answer.outcome)) this.history.changed();
    if (answer.outcome === "created" || answer.outcome === "moved") this.mergeBeacons(answer.beacons);
    if (answer.outcome === "selected") this.view.select(answer.beacons[0]?.id ?? null);
    if (answer.outcome === "moved" || answer.outcome === "deleted") this.view.select(null);
  }

  private async answerQuestion(id: string, yes: boolean): Promise<void> {
    try {
      const answer = await this.api.answerQuestion(id, yes ? "yes" : "no");
      this.menu.answered(answer);
      this.paintMenu();
      this.shown(answer);
    } catch (e) {
      this.view.showAsked([]);
      this.answer.error(e as Error);
    }
  }

  private async undo(): Promise<void> {
    if (!this.menu.busy) await this.history.undoLast();
  }

  // --- the live scene ----------------------------------------------------------------------

  private draw(): void {
    this.labelNames = new Map(this.state.labels.map((l: Label) => [l.id, l.name]));
    this.view.setLabels(this.state.labels);
    this.view.setBeacons(this.state.beacons, this.labelNames);
    this.hooks.seq = this.state.seq;
    this.fleet.sync();
    if (this.picked) this.showPicked();
  }

  private mergeBeacons(beacons: Beacon[]): void {
    if (!this.history.live) return;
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
    if (e.type.startsWith("Navigation")) void this.navigations.refresh(this.state, this.labelNames);
    this.stage.seen(e);
    this.prompts.seen(e);
    this.history.add(e);
    if (!this.history.live) return;
    // coalesce bursts (an Add of three beacons is three events) into one state read
    window.clearTimeout(this.refreshTimer);
    this.refreshTimer = window.setTimeout(() => void this.refresh(), 15);
  }

  private async refresh(): Promise<void> {
    try {
      const s = await this.api.state();
      if (this.history.live) {
        this.state = s;
        this.draw();
      }
    } catch (e) {
      $("conn").textContent = (e as Error).message;
    }
  }

  private async pollRobots(): Promise<void> {
    while (this.hooks.ready) {
      try {
        this.robots = await this.api.robots();
        this.view.setRobots(this.robots);
        this.fleet.setRobots(this.robots);
        this.drawMapsAndPaths();
        if (this.picked?.kind === "robot") this.showPicked();
      } catch {
        /* the next poll tries again */
      }
      await new Promise((r) => setTimeout(r, 200));
    }
  }

  private routesDrawn = new Set<string>();

  /** Routes being driven: their stops (the poses they were given) joined on the floor until they end. */
  private drawRoutes(navs: Navigation[]): void {
    const open = navs.filter((n) => n.waypoints.length > 1 && !DONE.has(n.status));
    for (const id of this.routesDrawn) if (!open.some((n) => n.id === id)) this.view.showRoute(id, [], ROUTE_DRIVEN);
    for (const n of open)
      this.view.showRoute(
        n.id,
        n.waypoints.map((w) => w.pose.position),
        ROUTE_DRIVEN,
      );
    this.routesDrawn = new Set(open.map((n) => n.id));
  }

  // --- the robots' maps and plans -------------------------------------------------------------

  private fetchingMap = new Set<string>();

  /** A map is fetched only when its digest changes; plans come with the robot list. */
  private drawMapsAndPaths(): void {
    for (const r of this.robots) {
      this.view.maps.showPath(r.robot_id, r.path, r.map?.map_from_target ?? IDENTITY);
      if (r.map && this.view.maps.digest(r.robot_id) !== r.map.digest && !this.fetchingMap.has(r.robot_id)) {
        void this.fetchMap(r.robot_id);
      }
    }
    this.view.invalidate();
  }

  private async fetchMap(robotId: string): Promise<void> {
    this.fetchingMap.add(robotId);
    try {
      const m = await this.api.robotMap(robotId);
      const arrived = performance.now();
      const cells = await decodeCells(m.data);
      this.view.maps.showMap(robotId, m, cells);
      this.view.render(); // now, not at the next frame: the arrival-to-drawn time is the page's own
      this.hooks.maps[robotId] = { digest: m.digest, cells: cells.length, arrived, drawn: performance.now() };
    } catch (e) {
      $("conn").textContent = `the map of ${robotId} could not be drawn: ${(e as Error).message}`;
    } finally {
      this.fetchingMap.delete(robotId);
    }
  }

  /** map ← target of the first robot that reported a map (null: none did; the inspector says identity). */
  private mapFromTarget(): RosTransform | null {
    return this.robots.find((r) => r.map)?.map?.map_from_target ?? null;
  }

  // --- WebXR ---------------------------------------------------------------------------------

  private async enterAr(): Promise<void> {
    await this.voice.ensureMic();
    this.xr = new XrController(
      this.view,
      {
        onPointer: (at) => this.movePointer(at),
        // the manual condition is MRNaB's gesture: press on the floor, drag to turn, release to confirm
        onPress: (down) => {
          if (this.menu.mode === "hand") void this.xrHand(down);
          else void this.voice.hold(down);
        },
        onNextMode: () => {
          if (this.menu.condition === "manual") {
            // the gesture baseline has one mode: Place, or off
            if (this.menu.mode === "off") this.menu.press("Beacon");
            void this.press(this.menu.mode === "hand" ? "Back" : "Place");
            return;
          }
          const order: Button[] = ["Add", "Edit", "Go", "Delete", "Off"];
          const current = { add: "Add", take: "Edit", place: "Edit", go: "Go", delete: "Delete" }[
            this.menu.mode as string
          ];
          if (this.menu.mode === "off") this.menu.press("Beacon");
          else if (this.menu.mode !== "menu") this.menu.press("Back");
          void this.press(order[(order.indexOf(current as Button) + 1) % order.length]);
        },
        onStep: (_step, note) => {
          $("voice").textContent = note;
        },
        onEnd: () => {
          this.view.placeTarget({ x: 0, y: 0, z: 0 }, 0);
          this.view.resize();
        },
      },
      $("overlay"),
    );
    this.hooks.xr = this.xr;
    try {
      await this.xr.enter();
    } catch (e) {
      this.answer.error(e as Error);
    }
  }
}
