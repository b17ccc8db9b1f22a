// Spoken commands: what the voice cut sent with the menu's mode, the pointer's trace and how the
// voice was captured; the answer into the store; a question's Yes or No; the calibration's
// sentences, which only the recogniser hears; and U, the undo.

import type { InteractionAnswer } from "./api";
import type { AnswerBox } from "./answers";
import type { PanelContext } from "./context";
import type { HistoryPanel } from "./history";
import type { PromptPanel } from "./prompt";
import type { PointerTrace } from "./sampler";
import { encodeWav } from "./wav";

/** The modes whose spoken keyword acts on one beacon (the pointed or picked one). */
export const ACTS_ON_BEACON = new Set(["take", "go", "delete"]);
/** How long a command waits for its draft's id: the server hears the command after the draft
 * anyway, so this only bounds a draft whose answer was lost. */
const DRAFT_WAIT_MS = 2000;

/** The draft of the command in progress: how much audio it heard, and its id once the server has it. */
interface Pending {
  samples: number;
  id: Promise<string | null>;
}

export class Commands {
  private askedTimer: number | undefined;
  private pending: Pending | null = null;

  constructor(
    private ctx: PanelContext,
    private answers: AnswerBox,
    private history: HistoryPanel,
    private prompts: PromptPanel,
  ) {
    ctx.store.subscribe((_s, a) => {
      if (a.type === "answered" && a.answer) this.shown(a.answer);
    });
  }

  /** The command so far, its voice paused: sent ahead, so that the server hears it while the
   * silence goes on (``closesInS``: until the VAD ends the command). Where a draft fails, the
   * command is heard whole. */
  draft(audio: Float32Array, trace: PointerTrace, closesInS: number): void {
    const s = this.ctx.store.state;
    const request = s.menu.request();
    if (s.prompt.calibrating || !request || s.menu.busy) return;
    const body = { mode: request.mode, pointer: [...trace.samples], closes_in_s: closesInS };
    const id = this.ctx.api.draft(encodeWav(audio), body).then(
      (d) => d.draft_id,
      () => null,
    );
    this.pending = { samples: audio.length, id };
  }

  /** The id of the draft that heard the start of ``audio``, if one did in time. */
  private async draftOf(audio: Float32Array): Promise<string | null> {
    const pending = this.pending;
    this.pending = null;
    if (!pending || pending.samples > audio.length) return null;
    const late = new Promise<null>((r) => setTimeout(() => r(null), DRAFT_WAIT_MS));
    return Promise.race([pending.id, late]);
  }

  async send(audio: Float32Array, trace: PointerTrace, held: boolean): Promise<void> {
    const { api, store } = this.ctx;
    if (store.state.prompt.calibrating) {
      await this.calibrationSaid(audio);
      return;
    }
    const s = store.state;
    const request = s.menu.request();
    if (!request || s.menu.busy) {
      this.pending = null;
      return;
    }
    const endOfSpeech = performance.now();
    store.dispatch({ type: "sent" });
    this.answers.working();
    let answer: InteractionAnswer | null = null;
    try {
      const draftId = await this.draftOf(audio);
      const robot = request.mode === "go" && s.robotId ? { robot_id: s.robotId } : {};
      // a beacon picked with Tab is what a keyboard user points at
      const tabbed = s.pickedByKeyboard && s.picked?.kind === "beacon" && ACTS_ON_BEACON.has(s.menu.mode);
      if (tabbed && s.picked && !request.beacon_id) request.beacon_id = s.picked.id;
      const capture = held ? "hold" : "listening";
      answer = await api.interact(
        encodeWav(audio),
        {
          ...request,
          ...robot,
          capture,
          dry_run: false,
          pointer: trace.samples,
          ...(draftId ? { draft_id: draftId } : {}),
        },
        crypto.randomUUID(),
      );
    } catch (e) {
      this.answers.fail(e as Error);
    }
    store.dispatch({ type: "answered", answer, endOfSpeech, at: performance.now() });
  }

  /** A calibration sentence: what the recogniser heard of it, shown; nothing is made or recorded. */
  private async calibrationSaid(audio: Float32Array): Promise<void> {
    try {
      this.prompts.heard((await this.ctx.api.stt(encodeWav(audio))).text.trim());
    } catch (e) {
      this.answers.fail(e as Error);
    }
  }

  /** An answer, spoken or pressed, in the answer box; the scene draws it from the store. */
  private shown(answer: InteractionAnswer): void {
    this.answers.show(answer);
    window.clearTimeout(this.askedTimer);
    if (answer.question) {
      // dropped by the server when it expires: drawn no longer than that
      const ms = answer.question.expires_in_s * 1000;
      this.askedTimer = window.setTimeout(() => this.ctx.store.dispatch({ type: "askedCleared" }), ms);
    }
    if (["created", "moved", "deleted"].includes(answer.outcome)) this.history.changed();
  }

  async answerQuestion(id: string, yes: boolean): Promise<void> {
    try {
      const answer = await this.ctx.api.answerQuestion(id, yes ? "yes" : "no");
      this.ctx.store.dispatch({ type: "answered", answer });
    } catch (e) {
      this.ctx.store.dispatch({ type: "askedCleared" });
      this.answers.fail(e as Error);
    }
  }

  async undo(): Promise<void> {
    if (!this.ctx.store.state.menu.busy) await this.history.undoLast();
  }
}
