// The participant's side of a study session: what the experimenter sent this device — the next
// trial's instructions, the paper's voice calibration ("Make an object here facing {place}", each
// place once, what the recogniser heard shown), or a questionnaire — large, one panel, answered on
// this device's token. Nothing shows while nothing was sent.

import type { Api, ApiEvent } from "./api";
import type { PanelContext } from "./context";
import { CONDITION_NAMES, sheet, type Instrument, type Read } from "./questionnaire";
import { $ } from "./dom";

type Shown = NonNullable<Awaited<ReturnType<Api["currentPrompt"]>>>;

const SHEET_TITLES: Record<string, string> = {
  sus: "System Usability Scale",
  "nasa-tlx": "NASA Task Load Index",
  demographics: "About you",
  overall: "At the end",
};

/** The panel's heading for a step. */
export function stepTitle(s: Shown): string {
  const p = s.prompt,
    condition = p.condition ? (CONDITION_NAMES[p.condition] ?? p.condition) : "";
  switch (p.step) {
    case "instructions":
      return `Your next trial${p.stage ? `, ${p.stage}` : ""}: ${condition}`;
    case "calibration":
      return "Voice calibration";
    default:
      return `${SHEET_TITLES[p.step] ?? p.step}${condition ? ` — after: ${condition}` : ""}`;
  }
}

export class PromptPanel {
  private shown: Shown | null = null;
  private said = 0; // the calibration prompt being spoken
  private read: () => Read = () => ({ missing: "the sheet" });
  private soon: number | undefined;

  constructor(private ctx: PanelContext) {
    ctx.store.subscribe((_s, a) => {
      if (a.type === "event") this.seen(a.event);
    });
    $("prompt-form").addEventListener("submit", (e) => {
      e.preventDefault();
      void this.submit();
    });
    $("prompt-next").addEventListener("click", () => this.next());
  }

  /** Whether a step shows on this device now. */
  get open(): boolean {
    return this.shown !== null;
  }

  /** Whether the microphone's commands go to the calibration (the recogniser only) now. */
  get calibrating(): boolean {
    return this.shown?.prompt.step === "calibration";
  }

  /** A study event may be a step sent to this device, or its end: read again, once for a burst. */
  private seen(e: ApiEvent): void {
    if (e.stream_type !== "study") return;
    window.clearTimeout(this.soon);
    this.soon = window.setTimeout(() => void this.refresh(), 50);
  }

  async refresh(): Promise<void> {
    try {
      const shown = await this.ctx.api.currentPrompt();
      if (shown?.prompt.seq !== this.shown?.prompt.seq) {
        this.shown = shown;
        this.said = 0;
        this.paint();
        this.ctx.store.dispatch({ type: "prompt", open: this.open, calibrating: this.calibrating });
      }
    } catch {
      /* the next event tries again */
    }
  }

  /** What the recogniser heard for the calibration prompt being spoken. */
  heard(text: string): void {
    $("prompt-heard").textContent = text ? `Heard: “${text}”` : "Nothing was heard: speak again, a little louder";
    $<HTMLButtonElement>("prompt-next").disabled = false;
  }

  private paint(): void {
    const s = this.shown,
      box = $("prompt-box");
    box.hidden = !s;
    if (!s) return;
    $("prompt-title").textContent = stepTitle(s);
    const step = s.prompt.step,
      form = $("prompt-fields");
    $("prompt-text").textContent = "";
    $("prompt-heard").textContent = "";
    $("prompt-next").hidden = step !== "calibration";
    $("prompt-submit").textContent =
      step === "instructions" ? "I have read this" : step === "calibration" ? "Done" : "Send my answers";
    form.replaceChildren();
    if (step === "instructions") {
      $("prompt-text").textContent = s.instruction ?? "The experimenter will explain this trial.";
    } else if (step === "calibration") {
      this.paintCalibration();
    } else {
      this.read = sheet(form, step as Instrument, s.prompt.participant, {
        tlx: s.tlx as "raw" | "weighted" | null,
        conditions: s.conditions,
      });
    }
    $("prompt-title").focus();
  }

  private paintCalibration(): void {
    const prompts = this.shown?.calibration ?? [],
      k = Math.min(this.said, prompts.length - 1);
    $("prompt-text").textContent = prompts.length
      ? `${k + 1} of ${prompts.length}. Hold Talk (or Space), point at the floor and say, in your own words if you like: “${prompts[k]}”`
      : "This room has no places yet.";
    const next = $<HTMLButtonElement>("prompt-next");
    next.disabled = true;
    next.textContent = k + 1 < prompts.length ? "Next sentence" : "Again";
  }

  private next(): void {
    this.said = (this.said + 1) % Math.max(1, this.shown?.calibration.length ?? 0);
    $("prompt-heard").textContent = "";
    this.paintCalibration();
  }

  private async submit(): Promise<void> {
    const s = this.shown;
    if (!s) return;
    const p = s.prompt;
    try {
      if (p.step !== "instructions" && p.step !== "calibration") {
        const filled = this.read();
        if ("missing" in filled) {
          this.ctx.notices.say(`${filled.missing}: not answered yet (every item needs an answer)`);
          return;
        }
        await this.ctx.api.answerSheet(p.study_id, {
          participant: p.participant,
          condition: (p.condition ?? null) as "mrpos" | "manual" | null,
          instrument: p.step as Instrument,
          answers: filled.answers,
          pairs: filled.pairs ?? null,
          text: filled.text ?? "",
        });
      }
      await this.ctx.api.promptDone(p.seq);
      this.ctx.notices.say(
        p.step === "instructions" || p.step === "calibration"
          ? "Thank you: the experimenter sees you are ready"
          : "Thank you: your answers are in",
      );
      this.shown = null;
      this.paint();
      this.ctx.store.dispatch({ type: "prompt", open: false, calibrating: false });
    } catch (e) {
      this.ctx.notices.fail(e as Error);
    }
  }
}
