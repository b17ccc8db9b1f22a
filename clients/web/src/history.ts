// The History panel: the audit log as a person reads it, time travel, and undo — of one event
// from the list, or (U) of the last change made from this page.

import type { ApiEvent, State } from "./api";
import type { PanelContext } from "./context";
import { $ } from "./dom";

/** The streams whose events a person takes back (a navigation is cancelled; a study's record stays). */
const UNDONE = new Set(["label", "beacon"]);

/** One log line: when, who, what, and what it was about. */
export function describeEvent(e: ApiEvent, labelNames: Map<string, string>): string {
  const when = (e.metadata.recorded_at ?? "").slice(11, 19);
  const actor = e.metadata.actor ? `${e.metadata.actor.name} (${e.metadata.actor.role})` : "?";
  const p = e.payload as {
    name?: string;
    label_id?: string | null;
    participant?: string;
    condition?: string;
    stage?: string;
    code?: string;
    instrument?: string;
    mode?: string;
    outcome?: string;
    transcript?: string;
  };
  const about = e.type.startsWith("Label")
    ? (labelNames.get(e.stream_id) ?? p.name ?? "")
    : e.stream_type === "trial" || e.stream_type === "study"
      ? [
          p.name,
          p.code,
          p.participant,
          p.condition,
          p.stage,
          p.instrument,
          p.mode && `${p.mode}: ${p.outcome}`,
          p.transcript && `“${p.transcript}”`,
        ]
          .filter(Boolean)
          .join(" ")
      : p.label_id
        ? `→ ${labelNames.get(p.label_id) ?? "?"}`
        : "";
  const undoes = e.metadata.undoes != null ? ` (undo of ${e.metadata.undoes})` : "";
  return `${when} ${actor}: ${e.type}${about ? ` ${about}` : ""}${undoes}`;
}

/** Why undoing ``e`` deserves a second press: it would delete a place that beacons face. */
export function undoWarning(e: ApiEvent, state: State): string | null {
  if (e.type !== "LabelCreated" && e.type !== "LabelRestored") return null;
  const facing = state.beacons.filter((b) => b.label_id === e.stream_id).length;
  if (!facing) return null;
  const name = state.labels.find((l) => l.id === e.stream_id)?.name ?? "this place";
  return `undoing event ${e.seq} deletes “${name}”, which ${facing} beacon${facing > 1 ? "s face" : " faces"}: press Undo again to go ahead`;
}

export class HistoryPanel {
  private travelAt: number | null = null;
  /** The compensating event of this page's latest History undo, while that is its latest change. */
  private lastListUndo: number | null = null;
  private early: ApiEvent[] | null = null; // live events that arrive while load() waits

  constructor(private ctx: PanelContext) {
    ctx.store.subscribe((_s, a) => {
      if (a.type === "event") this.add(a.event);
    });
    $("live").addEventListener("click", () => void this.travel(null));
    $("travel").addEventListener("input", (e) => void this.travel(Number((e.target as HTMLInputElement).value)));
  }

  get live(): boolean {
    return this.travelAt === null;
  }

  async load(seq: number): Promise<void> {
    this.early = [];
    const page = await this.ctx.api.events(Math.max(0, seq - 50), 50);
    // events the live stream brought while this page was on its way stay listed, once each
    const early = this.early.filter((e) => e.seq > (page.events.at(-1)?.seq ?? seq));
    this.early = null;
    $("history").replaceChildren();
    for (const e of [...page.events, ...early]) this.add(e);
    this.setHead(Math.max(page.head, ...early.map((e) => e.seq)));
  }

  private setHead(head: number): void {
    const slider = $("travel") as HTMLInputElement;
    slider.max = String(head);
    if (this.live) slider.value = String(head); // "now" keeps the knob at the right end
  }

  private add(e: ApiEvent): void {
    this.early?.push(e);
    this.setHead(e.seq);
    const li = document.createElement("li");
    li.value = e.seq;
    li.append(describeEvent(e, this.ctx.store.state.labelNames), " ");
    if (!UNDONE.has(e.stream_type)) {
      $("history").prepend(li);
      return;
    } // cancelled, or a study's record
    const undo = document.createElement("button");
    undo.textContent = "Undo";
    undo.setAttribute("aria-label", `Undo event ${e.seq}`);
    undo.addEventListener("click", () => void this.undoListed(e, undo));
    li.append(undo);
    $("history").prepend(li);
  }

  private async undoListed(e: ApiEvent, button: HTMLButtonElement): Promise<void> {
    const warning = button.dataset.armed ? null : undoWarning(e, this.ctx.store.state.room);
    if (warning) {
      button.dataset.armed = "1";
      button.textContent = "Undo anyway";
      this.ctx.notices.say(warning);
      return;
    }
    delete button.dataset.armed;
    button.textContent = "Undo";
    try {
      const r = await this.ctx.api.undoEvent(e.seq);
      this.lastListUndo = r.events.at(-1)?.seq ?? null;
      this.ctx.notices.say(`undone: event ${e.seq} (${e.type}); U takes this undo back`);
    } catch (err) {
      this.ctx.notices.fail(err as Error);
    }
  }

  /** A change made from this page by voice: U now takes that back, not an earlier list undo. */
  changed(): void {
    this.lastListUndo = null;
  }

  /** U: take back the last change made here — a History undo is a change too. */
  async undoLast(): Promise<void> {
    try {
      if (this.lastListUndo !== null) {
        const seq = this.lastListUndo;
        this.lastListUndo = null;
        await this.ctx.api.undoEvent(seq);
        this.ctx.notices.say(`taken back: the undo (event ${seq}) — event redone`);
        return;
      }
      const r = await this.ctx.api.undoLatest();
      this.ctx.notices.say(
        r.undone.length ? `undone: event${r.undone.length > 1 ? "s" : ""} ${r.undone.join(", ")}` : "nothing to undo",
      );
    } catch (err) {
      this.ctx.notices.fail(err as Error);
    }
  }

  private async travel(at: number | null): Promise<void> {
    this.travelAt = at;
    $("travel-at").textContent = at === null ? "now" : String(at);
    try {
      const s = await this.ctx.api.state(at ?? undefined);
      if (at === null) ($("travel") as HTMLInputElement).value = String(s.seq);
      this.ctx.store.dispatch({ type: "travelled", room: s, live: at === null });
    } catch (e) {
      this.ctx.notices.fail(e as Error);
    }
  }
}
