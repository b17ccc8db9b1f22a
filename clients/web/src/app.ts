// The page's composition root: one store, the views and panels that read it, the controllers
// (keyboard, pointer, voice, XR) that dispatch to it. Nothing here decides anything.

import { Api } from "./api";
import { AnswerBox } from "./answers";
import { Commands } from "./commands";
import type { PanelContext } from "./context";
import { FleetPanel } from "./fleet";
import { HistoryPanel } from "./history";
import { Inspector, bindInspector } from "./inspector";
import { bindKeyboard, nextPick } from "./keyboard";
import { Live } from "./live";
import type { Button } from "./menu";
import { bindMenu } from "./menu-view";
import { NavigationsPanel } from "./navigations";
import { bindPointer } from "./pointer-input";
import { Pointing } from "./pointing";
import { PromptPanel } from "./prompt";
import { SceneView } from "./scene";
import { bindScene } from "./scene-binding";
import { Session } from "./session";
import { StagePanel } from "./stage";
import { Store } from "./store";
import { Voice } from "./voice";
import { arSupported, type XrController } from "./xr";
import { xrController } from "./xr-input";
import { $ } from "./dom";

export class App {
  readonly store = new Store();
  readonly view = new SceneView($("scene"));
  xr: XrController | null = null;
  private readonly ctx: PanelContext;
  private readonly voice: Voice;
  private readonly session: Session;

  constructor(base = "") {
    const store = this.store,
      view = this.view;
    const answers = new AnswerBox(
      $("answer"),
      () => this.session.signOut(),
      (id, yes) => void commands.answerQuestion(id, yes),
    );
    const ctx: PanelContext = (this.ctx = { api: new Api(base, ""), store, notices: answers });
    bindScene(store, view);
    const history = new HistoryPanel(ctx),
      prompts = new PromptPanel(ctx),
      stage = new StagePanel(ctx),
      navigations = new NavigationsPanel($("navs"), ctx),
      fleet = new FleetPanel($("go-robot"), $("route-stops"), $("route-drive"), ctx);
    bindInspector(store, new Inspector($("inspector")), (p) =>
      p.kind !== "beacon"
        ? []
        : [
            { label: `Go: ${store.state.robotId ?? "nearest free robot"}`, run: () => void fleet.go(p.id) },
            { label: "Add to route", run: () => fleet.add(p.id) },
          ],
    );
    const commands = new Commands(ctx, answers, history, prompts);
    const pointing = new Pointing(ctx, view, history);
    this.voice = new Voice({
      // while a sheet or the instructions show, what is said is to the experimenter, not a command
      listening: () => (store.state.menu.listening && !store.state.prompt.open) || store.state.prompt.calibrating,
      pointer: () => store.state.pointer,
      status: (t) => ($("voice").textContent = t),
      speaking: (on, onset) => {
        store.dispatch({ type: "speaking", on, onset });
        $("voice").classList.toggle("speaking", on);
      },
      paused: (audio, trace, closesInS) => commands.draft(audio, trace, closesInS),
      command: (audio, trace, _cut, held) => commands.send(audio, trace, held),
    });
    const live = new Live(ctx, () => this.session.signOut());
    this.session = new Session(ctx, {
      signedIn: async () => {
        live.start();
        void history.load(store.state.room.seq);
        void navigations.refresh();
        void stage.refresh();
        void prompts.refresh();
        void ctx.api
          .me()
          .then((me) => ($("study-link").hidden = me.role !== "admin"))
          .catch(() => {}); // an older server: the experimenter's link stays hidden
        if (await arSupported()) $("enter-ar").hidden = false;
      },
      signedOut: () => live.stop(),
    });
    store.subscribe((s, _a, before) => {
      if (s.connection !== before.connection) $("conn").textContent = s.connection;
      if (s.prompt.calibrating && !before.prompt.calibrating) void this.voice.ensureMic(); // it listens in any mode
    });
    const press = (b: Button) => void this.press(b, pointing);
    const talk = (held: boolean) => void this.voice.hold(held);
    bindMenu(store, press);
    bindPointer(view, store, pointing, talk);
    bindKeyboard(view.canvas, {
      press,
      talk,
      step: (d, m) => pointing.step(d, m),
      handKey: () => pointing.key(),
      undo: () => void commands.undo(),
      calibrate: () => void this.voice.calibrate(),
      tab: (step) => {
        const picked = nextPick(store.state, step);
        store.dispatch({ type: "picked", picked, byKeyboard: true });
        return picked !== null;
      },
      placingByHand: () => store.state.menu.mode === "hand",
      clearPick: () => store.dispatch({ type: "picked", picked: null }),
    });
    $("undo").addEventListener("click", () => void commands.undo());
    $("calibrate").addEventListener("click", () => void this.voice.calibrate());
    $("enter-ar").addEventListener("click", () => void this.enterAr(pointing, press, talk));
    $("route-all").addEventListener("click", () => fleet.addAll());
    $("route-clear").addEventListener("click", () => fleet.clear());
    addEventListener("resize", () => view.resize());
  }

  async start(): Promise<void> {
    const token = this.session.fromLink();
    if (token) await this.session.signIn(token);
    else this.session.showForm("");
  }

  /** A menu button (or its key): the preview shows at once where a command would land. */
  private async press(b: Button, pointing: Pointing): Promise<void> {
    this.store.dispatch({ type: "pressed", button: b });
    const mode = this.store.state.menu.mode;
    if (mode === "add" || mode === "place") pointing.move(this.store.state.pointer ?? pointing.centre());
    if (this.store.state.menu.listening) await this.voice.ensureMic();
  }

  private async enterAr(pointing: Pointing, press: (b: Button) => void, talk: (held: boolean) => void): Promise<void> {
    await this.voice.ensureMic();
    const status = (t: string) => ($("voice").textContent = t);
    this.xr = xrController(this.ctx, this.view, pointing, { press, talk, status });
    try {
      await this.xr.enter();
    } catch (e) {
      this.ctx.notices.fail(e as Error);
    }
  }
}
