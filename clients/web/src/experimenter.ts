// The experimenter's side of a study (an admin token's page): pick or create a study, register a
// participant, see which condition and stage comes next in their counterbalanced order, start the
// trial on the headset they use and end it, watch its time and counts, and take the answer sheets
// after each condition. The participant's page needs nothing but the trial on its token.

import type { Api, Study, Trial } from "./api";
import { sheet, type Instrument, type Read } from "./questionnaire";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

export interface Next { condition: string; stage: string }

/** The first of a participant's (condition, stage) pairs, in their order, with no ended trial. */
export function nextUp(study: Study, code: string, trials: Trial[]): Next | null {
  const order = study.participants.find((p) => p.code === code)?.order ?? [];
  for (const condition of order) {
    for (const stage of study.stages) {
      const done = trials.some((t) => t.participant === code && t.condition === condition && t.stage === stage.name && !t.running);
      if (!done) return { condition, stage: stage.name };
    }
  }
  return null;
}

export class ExperimenterPanel {
  private studies: Study[] = [];
  private trials: Trial[] = [];
  private running: Trial | null = null;
  private timer: number | undefined;
  private answers: () => Read = () => ({ missing: "the sheet" });

  constructor(private api: Api, private say: (text: string) => void, private fail: (e: Error) => void) {
    $("study-pick").addEventListener("change", () => void this.reload());
    $("study-paper").addEventListener("click", () => void this.createPaper());
    $("participant-add").addEventListener("click", () => void this.register());
    $("participant-pick").addEventListener("change", () => { this.paint(); this.showSheet(); }); // their own pair order
    $("trial-start").addEventListener("click", () => void this.start());
    $("trial-end").addEventListener("click", () => void this.end());
    $("sheet-instrument").addEventListener("change", () => this.showSheet());
    $("sheet-form").addEventListener("submit", (e) => { e.preventDefault(); void this.submitSheet(); });
    $("study-report").addEventListener("click", () => void this.download());
  }

  private get study(): Study | null {
    return this.studies.find((s) => s.id === $<HTMLSelectElement>("study-pick").value) ?? null;
  }

  private get participant(): string {
    return $<HTMLSelectElement>("participant-pick").value;
  }

  /** Shown to admins only: the studies, and the one picked. */
  async open(): Promise<void> {
    $("study-box").hidden = false;
    this.showSheet();
    await this.reload();
  }

  private async reload(keep?: string): Promise<void> {
    try {
      this.studies = await this.api.studies();
      const pick = $<HTMLSelectElement>("study-pick");
      const chosen = keep ?? pick.value;
      pick.replaceChildren(...this.studies.map((s) => new Option(s.name, s.id, false, s.id === chosen)));
      if (!chosen && this.studies.length) pick.value = this.studies[this.studies.length - 1].id;
      this.trials = this.study ? await this.api.trials(this.study.id) : [];
      this.running = this.trials.find((t) => t.running) ?? null;
      this.follow();
      this.paint();
    } catch (e) { this.fail(e as Error); }
  }

  private async createPaper(): Promise<void> {
    try {
      const created = await this.api.createStudy(await this.api.paperStudy());
      this.say(`study “${created.name}” created: ${created.stages.map((s) => `${s.name} (${s.targets.length} targets)`).join(", ")}`);
      await this.reload(created.id);
    } catch (e) { this.fail(e as Error); }
  }

  private async register(): Promise<void> {
    const input = $<HTMLInputElement>("participant-code");
    if (!this.study || !input.value.trim()) return;
    try {
      const p = await this.api.register(this.study.id, input.value.trim());
      this.say(`${p.code} registered: ${p.order.join(" then ")}`);
      input.value = "";
      await this.reload();
      $<HTMLSelectElement>("participant-pick").value = p.code;
      this.paint();
    } catch (e) { this.fail(e as Error); }
  }

  private async start(): Promise<void> {
    const study = this.study, next = study && nextUp(study, this.participant, this.trials);
    const token = $<HTMLInputElement>("trial-token").value.trim();
    if (!study || !next) return;
    if (!token) { this.say("name the headset token the participant uses"); return; }
    try {
      this.running = await this.api.startTrial(study.id, {
        participant: this.participant, condition: next.condition as "mrpos" | "manual", stage: next.stage, token_name: token,
        participant_ends: $<HTMLInputElement>("trial-self-end").checked,
      });
      this.say(`started: ${this.participant} · ${next.condition} · ${next.stage} on ${token}`);
      await this.reload();
    } catch (e) { this.fail(e as Error); }
  }

  private async end(): Promise<void> {
    if (!this.running) return;
    try {
      const ended = await this.api.endTrial(this.running.id);
      const m = ended.metrics;
      const loc = m.location_error_mean_m === null ? "no beacon" : `${(m.location_error_mean_m * 100).toFixed(1)} cm, ${m.rotation_error_mean_deg!.toFixed(1)}°`;
      this.say(`ended: ${m.duration_s.toFixed(1)} s, ${m.adds} add, ${m.edits} edit, ${loc}, ${m.missing} missing`);
      await this.reload();
    } catch (e) { this.fail(e as Error); }
  }

  /** While a trial runs its time and counts are read each second (they are the log's, so exact). */
  private follow(): void {
    window.clearInterval(this.timer);
    if (!this.running) return;
    this.timer = window.setInterval(async () => {
      if (!this.running) return;
      try { this.running = await this.api.trial(this.running.id); } catch { return; }
      if (!this.running.running) void this.reload(); // the participant said they were done
      this.paintLive();
    }, 1000);
  }

  private paint(): void {
    const study = this.study;
    const people = $<HTMLSelectElement>("participant-pick");
    const chosen = people.value;
    people.replaceChildren(...(study?.participants ?? []).map((p) => {
      const next = nextUp(study!, p.code, this.trials);
      return new Option(`${p.code} (${p.order.join(" → ")}): ${next ? `next ${next.condition} · ${next.stage}` : "done"}`, p.code, false, p.code === chosen);
    }));
    const next = study && this.participant ? nextUp(study, this.participant, this.trials) : null;
    const start = $<HTMLButtonElement>("trial-start");
    start.disabled = !next || !!this.running;
    start.textContent = next ? `Start ${next.condition} · ${next.stage} for ${this.participant}` : "Start";
    $<HTMLButtonElement>("trial-end").disabled = !this.running;
    const conditions = $<HTMLSelectElement>("sheet-condition");
    // the sheet is taken after a condition: by default the one of the participant's last ended trial
    const last = this.trials.filter((t) => t.participant === this.participant && !t.running).at(-1)?.condition;
    conditions.replaceChildren(...(study?.conditions ?? []).map((c) => new Option(c, c, false, c === last)));
    this.paintLive();
  }

  private paintLive(): void {
    const t = this.running;
    $("trial-live").textContent = t
      ? `running: ${t.participant} · ${t.condition} · ${t.stage} on ${t.token_name} · ${t.metrics.duration_s.toFixed(1)} s · ${t.metrics.adds} add, ${t.metrics.edits} edit, ${t.metrics.ignored} ignored`
      : "no trial running";
  }

  /** The report of the trials ended so far (CSV files, box plots, report.html), saved as a zip. */
  private async download(): Promise<void> {
    const study = this.study;
    if (!study) return;
    try {
      const zip = await this.api.report(study.id);
      const a = Object.assign(document.createElement("a"), { href: URL.createObjectURL(zip), download: `${study.name.replace(/[^A-Za-z0-9_-]+/g, "-")}-report.zip` });
      a.click();
      setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
      this.say(`report of ${this.trials.filter((t) => !t.running).length} ended trials saved: open report.html in the zip`);
    } catch (e) { this.fail(e as Error); }
  }

  private showSheet(): void {
    this.answers = sheet($("sheet-fields"), $<HTMLSelectElement>("sheet-instrument").value as Instrument, this.participant);
  }

  private async submitSheet(): Promise<void> {
    const study = this.study, filled = this.answers();
    if (!study || !this.participant) return;
    if ("missing" in filled) { this.say(`${filled.missing} is not answered yet: every item needs an answer`); return; }
    const instrument = $<HTMLSelectElement>("sheet-instrument").value as Instrument;
    try {
      const s = await this.api.answerSheet(study.id, { participant: this.participant, condition: $<HTMLSelectElement>("sheet-condition").value as "mrpos" | "manual", instrument, ...filled });
      this.say(`${s.participant}'s ${instrument.toUpperCase()} for ${s.condition}: ${s.score.toFixed(1)}`);
      this.showSheet();
    } catch (e) { this.fail(e as Error); }
  }
}
