// The paper's Stage button (experimental control): the trial running on this token — participant,
// condition, stage, time since its start — and "Done" when the experimenter lets the participant
// end it. Nothing shows while no trial runs.

import type { ApiEvent, Trial } from "./api";
import type { PanelContext } from "./context";
import type { Condition } from "./menu";
import { $ } from "./dom";

/** What the Stage line says of a trial ``elapsed_s`` after its start. */
export function describeTrial(t: Trial | null, elapsed_s: number): string {
  if (!t) return "no trial running on this headset";
  const m = t.metrics;
  return `${t.participant} · ${t.condition} · ${t.stage} · ${elapsed_s.toFixed(0)} s · ${m.adds} add, ${m.edits} edit`;
}

export class StagePanel {
  private trial: Trial | null = null;
  private timer: number | undefined;
  private soon: number | undefined;

  constructor(private ctx: PanelContext) {
    ctx.store.subscribe((_s, a) => {
      if (a.type === "event") this.seen(a.event);
    });
    $("stage").addEventListener("click", () => {
      $("stage-box").hidden = !$("stage-box").hidden;
      this.paint();
    });
    $("stage-done").addEventListener("click", () => void this.done());
  }

  /** An event of the page's stream: a trial's start or end, or a beacon change while one runs (its
   * counts), is read again — once for a burst (an Add of three beacons is three events). */
  private seen(e: ApiEvent): void {
    if (e.stream_type !== "trial" && !(this.trial && e.stream_type === "beacon")) return;
    window.clearTimeout(this.soon);
    this.soon = window.setTimeout(() => void this.refresh(), 50);
  }

  /** Reads the trial running on this token. */
  async refresh(): Promise<void> {
    try {
      this.trial = await this.ctx.api.currentTrial();
    } catch {
      return;
    } // the next event tries again
    window.clearInterval(this.timer);
    if (this.trial?.running) this.timer = window.setInterval(() => this.paint(), 1000);
    this.ctx.store.dispatch({ type: "condition", condition: (this.trial?.condition as Condition) ?? null });
    this.paint();
  }

  private paint(): void {
    const t = this.trial;
    const elapsed = t ? (Date.now() - Date.parse(t.started_at)) / 1000 : 0;
    $("stage-status").textContent = describeTrial(t, Math.max(0, elapsed));
    $("stage").classList.toggle("running", !!t);
    const done = $<HTMLButtonElement>("stage-done");
    done.hidden = !t;
    done.disabled = !t?.participant_ends;
    done.title = t && !t.participant_ends ? "the experimenter ends this stage" : "";
  }

  private async done(): Promise<void> {
    if (!this.trial) return;
    try {
      const ended = await this.ctx.api.endTrial(this.trial.id);
      this.ctx.notices.say(`${ended.stage} done in ${ended.metrics.duration_s.toFixed(1)} s`);
      this.trial = null;
      window.clearInterval(this.timer);
      this.ctx.store.dispatch({ type: "condition", condition: null });
      this.paint();
    } catch (e) {
      this.ctx.notices.fail(e as Error);
    }
  }
}
