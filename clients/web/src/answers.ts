// The answer line: what the server made of the last command, why, and how the speech was read.

import { ApiError, type InteractionAnswer } from "./api";

function line(className: string, text: string): HTMLDivElement {
  const d = document.createElement("div");
  if (className) d.className = className;
  d.textContent = text;
  return d;
}

export class AnswerBox {
  constructor(private box: HTMLElement, private onUnauthorized: () => void) {}

  say(text: string): void { this.box.replaceChildren(line("said", text)); }

  working(): void { this.box.replaceChildren(line("working", "working…")); }

  show(a: InteractionAnswer): void {
    const ms = `${Math.round((a.timing.total_s ?? 0) * 1000)} ms`;
    // the server's reason quotes what it heard: the transcript is then not printed twice
    const quoted = !!a.reason && !!a.transcript && a.reason.includes(`'${a.transcript}'`);
    this.box.replaceChildren(line(`outcome ${a.outcome}`, `${a.outcome}${a.labels.length ? `: ${a.labels.join(", ")}` : ""} (${ms})`));
    if (!quoted) this.box.append(line("heard", `heard “${a.transcript}”`));
    if (a.reason) this.box.append(line("reason", a.reason));
    if (a.notes.length) { // how the speech was read: names dropped as talk, rescored, the second model
      const notes = document.createElement("ul");
      notes.className = "notes";
      for (const n of a.notes) {
        const li = document.createElement("li");
        li.textContent = n;
        notes.append(li);
      }
      this.box.append(notes);
    }
  }

  error(e: Error): void {
    this.box.replaceChildren(line("error", e.message));
    if (e instanceof ApiError && e.status === 401) this.onUnauthorized();
  }
}
