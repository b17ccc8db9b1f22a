// The experimenter's page (/study/, an admin token), made for a laptop beside the participant:
// the study and its participants in their allocated orders, one button per step of a session
// (consent, practice, trial, sheets), the running trial's time and counts, and the room from above
// with the stage's target marks and the trial's beacons scored against them.

import type { Api, Beacon, Label, Participant, Schemas, Study, Trial } from "./api";
import { drawTopView, plural, topView } from "./marks";
import { sheet, type Instrument, type Read } from "./questionnaire";
import { $ } from "./dom";

export interface Next {
  condition: string;
  stage: string;
}
const ONCE = new Set<Instrument>(["demographics", "overall"]); // sheets answered once per participant
export type Step = Schemas["PromptCreate"]["step"];

const STEP_NAMES: Record<string, string> = {
  instructions: "the instructions",
  calibration: "the voice calibration",
  sus: "the SUS",
  "nasa-tlx": "the NASA-TLX",
  demographics: "about you",
  overall: "at the end",
  none: "nothing",
};

/** What the experimenter reads of the step last sent to a device. */
export function deviceLine(p: Schemas["Prompt"] | undefined): string {
  if (!p || p.step === "none") return "nothing sent to the participant's device";
  const what = [STEP_NAMES[p.step] ?? p.step, p.condition && `for ${p.condition}`, p.stage].filter(Boolean).join(" ");
  return `${p.token_name} shows ${what} to ${p.participant}: ${p.done ? "done" : "waiting for them"}`;
}

/** The first of a participant's (condition, stage) pairs, in their order, with no ended scored
 * trial (a practice round does not count). */
export function nextUp(study: Study, code: string, trials: Trial[]): Next | null {
  const order = study.participants.find((p) => p.code === code)?.order ?? [];
  for (const condition of order) {
    for (const stage of study.stages) {
      const done = trials.some(
        (t) =>
          t.participant === code && t.condition === condition && t.stage === stage.name && !t.running && !t.practice,
      );
      if (!done) return { condition, stage: stage.name };
    }
  }
  return null;
}

/** How a participant's consent reads in the table. */
export function consentLine(p: Participant): string {
  if (!p.consent) return "not yet";
  return `version ${p.consent.version}, ${p.consent.at.replace("T", " ").slice(0, 16)} UTC`;
}

export class ExperimenterPage {
  private studies: Study[] = [];
  private trials: Trial[] = [];
  private running: Trial | null = null;
  private labels: Label[] = [];
  private beacons: Beacon[] = [];
  private timer: number | undefined;
  private deviceTimer: number | undefined;
  private sheetFor: string | null = null; // the study the sheet form was laid out for
  private answers: () => Read = () => ({ missing: "the sheet" });

  constructor(
    private api: Api,
    private say: (text: string) => void,
    private fail: (e: Error) => void,
  ) {
    $("study-pick").addEventListener("change", () => void this.reload());
    $("study-paper").addEventListener("click", () => void this.createPaper());
    $("participant-form").addEventListener("submit", (e) => {
      e.preventDefault();
      void this.register();
    });
    $("participant-pick").addEventListener("change", () => {
      this.paint();
      this.showSheet();
    });
    $("consent-record").addEventListener("click", () => void this.recordConsent());
    $("practice-start").addEventListener("click", () => void this.start(true));
    $("trial-start").addEventListener("click", () => void this.start(false));
    $("trial-end").addEventListener("click", () => void this.end());
    $("sheet-instrument").addEventListener("change", () => this.showSheet());
    $("sheet-form").addEventListener("submit", (e) => {
      e.preventDefault();
      void this.submitSheet();
    });
    $("study-report").addEventListener("click", () => void this.download());
    for (const step of [
      "demographics",
      "instructions",
      "calibration",
      "none",
      "sus",
      "nasa-tlx",
      "overall",
    ] as Step[]) {
      $(`send-${step}`).addEventListener("click", () => void this.send(step));
    }
  }

  private get study(): Study | null {
    return this.studies.find((s) => s.id === $<HTMLSelectElement>("study-pick").value) ?? null;
  }

  private get participant(): string {
    return $<HTMLSelectElement>("participant-pick").value;
  }

  async open(): Promise<void> {
    this.showSheet();
    await this.reload();
  }

  private async reload(keep?: string): Promise<void> {
    try {
      const [studies, state] = await Promise.all([this.api.studies(), this.api.state()]);
      this.studies = studies;
      this.labels = state.labels;
      this.beacons = state.beacons;
      const pick = $<HTMLSelectElement>("study-pick");
      const chosen = keep ?? pick.value;
      pick.replaceChildren(...this.studies.map((s) => new Option(s.name, s.id, false, s.id === chosen)));
      if (!chosen && this.studies.length) pick.value = this.studies[this.studies.length - 1].id;
      this.trials = this.study ? await this.api.trials(this.study.id) : [];
      this.running = this.trials.find((t) => t.running) ?? null;
      this.follow();
      this.paint();
      if (this.sheetFor !== (this.study?.id ?? null)) this.showSheet(); // the study says which TLX; a reload keeps answers typed
      this.watchDevice();
    } catch (e) {
      this.fail(e as Error);
    }
  }

  private async createPaper(): Promise<void> {
    try {
      // the paper's counting rule: ignored commands in their own column, not as actions
      const created = await this.api.createStudy({ ...(await this.api.paperStudy()), count_ignored: false });
      this.say(
        `study “${created.name}” created: ${created.stages.map((s) => `${s.name} (${s.targets.length} targets)`).join(", ")}`,
      );
      await this.reload(created.id);
    } catch (e) {
      this.fail(e as Error);
    }
  }

  private async register(): Promise<void> {
    const input = $<HTMLInputElement>("participant-code");
    if (!this.study || !input.value.trim()) return;
    try {
      const p = await this.api.register(this.study.id, input.value.trim());
      this.say(`${p.code} registered: ${p.order.join(" then ")}; record their consent next`);
      input.value = "";
      await this.reload();
      $<HTMLSelectElement>("participant-pick").value = p.code;
      this.paint();
      this.showSheet();
    } catch (e) {
      this.fail(e as Error);
    }
  }

  private async recordConsent(): Promise<void> {
    const study = this.study,
      text = study?.consent.at(-1);
    if (!study || !text || !this.participant) return;
    try {
      const agreed = await this.api.consent(study.id, this.participant, text.version);
      this.say(`${agreed.participant}'s consent to version ${agreed.version} recorded`);
      await this.reload();
    } catch (e) {
      this.fail(e as Error);
    }
  }

  /** Sends ``step`` to the participant's device: the next trial's instructions, the calibration,
   * or a sheet (a SUS or NASA-TLX after the condition the sheet form names). */
  private async send(step: Step): Promise<void> {
    const study = this.study,
      token = $<HTMLInputElement>("trial-token").value.trim();
    if (!study || !this.participant) return;
    if (!token) {
      this.say("name the participant's device (its token) first");
      $("trial-token").focus();
      return;
    }
    const next = nextUp(study, this.participant, this.trials);
    const sheetCondition = $<HTMLSelectElement>("sheet-condition").value || null;
    const condition =
      step === "instructions"
        ? (next?.condition ?? null)
        : step === "sus" || step === "nasa-tlx"
          ? sheetCondition
          : null;
    const stage = step === "instructions" ? (next?.stage ?? null) : null;
    try {
      await this.api.sendPrompt(study.id, {
        token_name: token,
        participant: this.participant,
        step,
        condition: condition as "mrpos" | "manual" | null,
        stage,
      });
      await this.reload();
    } catch (e) {
      this.fail(e as Error);
    }
  }

  private async start(practice: boolean): Promise<void> {
    const study = this.study,
      next = study && nextUp(study, this.participant, this.trials);
    const token = $<HTMLInputElement>("trial-token").value.trim();
    if (!study || !next) return;
    if (!token) {
      this.say("name the headset token the participant uses");
      $("trial-token").focus();
      return;
    }
    try {
      this.running = await this.api.startTrial(study.id, {
        participant: this.participant,
        condition: next.condition as "mrpos" | "manual",
        stage: next.stage,
        token_name: token,
        participant_ends: $<HTMLInputElement>("trial-self-end").checked,
        practice,
        clear_room: true,
      });
      const cleared = this.running.cleared.length ? `, ${this.running.cleared.length} beacons cleared` : "";
      this.say(
        `${practice ? "practice" : "started"}: ${this.participant} · ${next.condition} · ${next.stage} on ${token}${cleared}`,
      );
      await this.reload();
    } catch (e) {
      this.fail(e as Error);
    }
  }

  private async end(): Promise<void> {
    if (!this.running) return;
    try {
      const ended = await this.api.endTrial(this.running.id, $<HTMLInputElement>("trial-restore").checked);
      const m = ended.metrics;
      const loc =
        m.location_error_mean_m === null
          ? "no beacon"
          : `${(m.location_error_mean_m * 100).toFixed(1)} cm, ${(m.rotation_error_mean_deg ?? 0).toFixed(1)}°`;
      const what = ended.practice ? "practice ended" : "ended";
      this.say(`${what}: ${m.duration_s.toFixed(1)} s, ${m.adds} add, ${m.edits} edit, ${loc}, ${m.missing} missing`);
      await this.reload();
    } catch (e) {
      this.fail(e as Error);
    }
  }

  /** While a trial runs its time, counts and beacons are read each second (the log's, so exact). */
  private follow(): void {
    window.clearInterval(this.timer);
    if (!this.running) return;
    this.timer = window.setInterval(async () => {
      if (!this.running) return;
      try {
        [this.running, this.beacons] = await Promise.all([
          this.api.trial(this.running.id),
          this.api.state().then((s) => s.beacons),
        ]);
      } catch {
        return;
      } // the next tick (a second later) asks again; a failed poll shows nothing new
      if (!this.running.running) void this.reload(); // the participant said they were done
      this.paintLive();
    }, 1000);
  }

  /** While a step waits on the participant's device, the study is read every 2 s (done or not). */
  private watchDevice(): void {
    window.clearInterval(this.deviceTimer);
    const token = $<HTMLInputElement>("trial-token").value.trim();
    const waiting = this.study?.prompts.some((p) => p.token_name === token && !p.done && p.step !== "none");
    if (!waiting) return;
    this.deviceTimer = window.setInterval(() => void this.reload(), 2000);
  }

  private paint(): void {
    const study = this.study;
    const pick = $<HTMLSelectElement>("participant-pick");
    const chosen = pick.value;
    const people = study?.participants ?? [];
    pick.replaceChildren(...people.map((p) => new Option(p.code, p.code, false, p.code === chosen)));
    if (!pick.value && people.length) pick.value = people[people.length - 1].code;
    const rows = !study
      ? []
      : people.map((p) => {
          const tr = document.createElement("tr");
          const next = nextUp(study, p.code, this.trials);
          const withdrawn = study.withdrawn.includes(p.code);
          const cells = [
            p.code,
            p.order.join(" → "),
            consentLine(p),
            withdrawn ? "withdrew" : next ? `${next.condition} · ${next.stage}` : "done",
          ];
          tr.replaceChildren(
            ...cells.map((text, i) =>
              Object.assign(document.createElement(i ? "td" : "th"), {
                textContent: text,
                ...(i ? {} : { scope: "row" }),
              }),
            ),
          );
          tr.classList.toggle("picked", p.code === pick.value);
          return tr;
        });
    $("people-table")
      .querySelector("tbody")
      ?.replaceChildren(...rows);
    const who = people.find((p) => p.code === pick.value) ?? null;
    const text = study?.consent.at(-1);
    $("consent-summary").textContent = text ? `The consent text, version ${text.version}` : "The consent text";
    $("consent-text").textContent = text?.text ?? "";
    $("consent-state").textContent = who ? `${who.code}: consent ${consentLine(who)}` : "register a participant first";
    const consentBtn = $<HTMLButtonElement>("consent-record");
    consentBtn.disabled = !who || !text || !!who.consent;
    consentBtn.textContent = who?.consent ? "Consent recorded" : `Record consent${who ? ` of ${who.code}` : ""}`;
    const next = study && who ? nextUp(study, who.code, this.trials) : null;
    const ready = !!next && !!who?.consent && !this.running;
    const start = $<HTMLButtonElement>("trial-start"),
      practice = $<HTMLButtonElement>("practice-start");
    start.disabled = !ready;
    practice.disabled = !ready;
    start.textContent = next && who ? `Start ${next.condition} · ${next.stage} for ${who.code}` : "Start";
    practice.textContent = next ? `Practice ${next.condition} · ${next.stage}` : "Practice";
    $<HTMLButtonElement>("trial-end").disabled = !this.running;
    const token = $<HTMLInputElement>("trial-token").value.trim();
    $("device-state").textContent = deviceLine(study?.prompts.find((p) => p.token_name === token));
    const conditions = $<HTMLSelectElement>("sheet-condition");
    // the sheet is taken after a condition: by default the one of the participant's last scored trial
    const last = this.trials
      .filter((t) => t.participant === this.participant && !t.running && !t.practice)
      .at(-1)?.condition;
    conditions.replaceChildren(...(study?.conditions ?? []).map((c) => new Option(c, c, false, c === last)));
    this.paintLive();
  }

  private paintLive(): void {
    const t = this.running;
    $("trial-live").textContent = t
      ? `running${t.practice ? " (practice)" : ""}: ${t.participant} · ${t.condition} · ${t.stage} on ${t.token_name} · ${t.metrics.duration_s.toFixed(1)} s · ${t.metrics.adds} add, ${t.metrics.edits} edit, ${t.metrics.ignored} ignored, ${t.metrics.refused} refused`
      : "no trial running";
    const study = this.study;
    const stageName =
      t?.stage ??
      (study && this.participant ? nextUp(study, this.participant, this.trials)?.stage : undefined) ??
      study?.stages[0]?.name;
    const stage = study?.stages.find((s) => s.name === stageName);
    $("room-stage").textContent = stage
      ? `${stage.name}: ${plural(stage.targets.length, "target mark")}${t ? "; the running trial's beacons" : "; the beacons standing"}`
      : "no study yet";
    if (stage) drawTopView($("topview") as unknown as SVGSVGElement, topView(stage, this.beacons, this.labels, t));
  }

  /** The report of the trials ended so far (CSV files, box plots, report.html), saved as a zip. */
  private async download(): Promise<void> {
    const study = this.study;
    if (!study) return;
    try {
      const zip = await this.api.report(study.id);
      const a = Object.assign(document.createElement("a"), {
        href: URL.createObjectURL(zip),
        download: `${study.name.replace(/[^A-Za-z0-9_-]+/g, "-")}-report.zip`,
      });
      a.click();
      setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
      const scored = this.trials.filter((t) => !t.running && !t.practice).length;
      this.say(`report of ${scored} ended trials saved (practice rounds listed apart): open report.html in the zip`);
    } catch (e) {
      this.fail(e as Error);
    }
  }

  private showSheet(): void {
    const study = this.study,
      instrument = $<HTMLSelectElement>("sheet-instrument").value as Instrument;
    this.sheetFor = study?.id ?? null;
    document.querySelectorAll<HTMLElement>("[for=sheet-condition], #sheet-condition").forEach((e) => {
      e.hidden = ONCE.has(instrument);
    }); // answered once per participant: about no condition
    this.answers = sheet($("sheet-fields"), instrument, this.participant, {
      tlx: (study?.tlx ?? null) as "raw" | "weighted" | null,
      conditions: study?.conditions,
    });
  }

  private async submitSheet(): Promise<void> {
    const study = this.study,
      filled = this.answers();
    if (!study || !this.participant) return;
    if ("missing" in filled) {
      this.say(`${filled.missing} is not answered yet: every item needs an answer`);
      return;
    }
    const instrument = $<HTMLSelectElement>("sheet-instrument").value as Instrument;
    const condition = ONCE.has(instrument)
      ? null
      : ($<HTMLSelectElement>("sheet-condition").value as "mrpos" | "manual");
    try {
      const s = await this.api.answerSheet(study.id, {
        participant: this.participant,
        condition,
        instrument,
        text: "",
        ...filled,
      });
      this.say(
        ONCE.has(instrument)
          ? `${s.participant}'s ${instrument} sheet saved`
          : `${s.participant}'s ${instrument.toUpperCase()} for ${s.condition}: ${s.score.toFixed(1)}`,
      );
      this.showSheet();
    } catch (e) {
      this.fail(e as Error);
    }
  }
}
