// The answer line: what the server made of the last command, why, and how the speech was read.

import { ApiError, type InteractionAnswer } from "./api";

function line(className: string, text: string): HTMLDivElement {
  const d = document.createElement("div");
  if (className) d.className = className;
  d.textContent = text;
  return d;
}

export class AnswerBox {
  /** onAnswer: the person pressed Yes or No on an asked answer. */
  constructor(
    private box: HTMLElement,
    private onUnauthorized: () => void,
    private onAnswer: (questionId: string, yes: boolean) => void = () => {},
  ) {}

  /** An asked answer's question: its line (the reason), and Yes and No. */
  private asking(id: string): HTMLDivElement {
    const d = line("question", "");
    const text = document.createElement("span");
    text.className = "reason";
    d.append(text);
    for (const [label, yes] of [
      ["Yes", true],
      ["No", false],
    ] as const) {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = label;
      b.className = `answer-${label.toLowerCase()}`;
      b.addEventListener("click", () => this.onAnswer(id, yes));
      d.append(b);
    }
    return d;
  }

  say(text: string): void {
    this.box.replaceChildren(line("said", text));
  }

  working(): void {
    this.box.replaceChildren(line("working", "working…"));
  }

  show(a: InteractionAnswer): void {
    const ms = `${Math.round((a.timing.total_s ?? 0) * 1000)} ms`;
    // the server's reason quotes what it heard: the transcript is then not printed twice
    const quoted = !!a.reason && !!a.transcript && a.reason.includes(`'${a.transcript}'`);
    this.box.replaceChildren(
      line(`outcome ${a.outcome}`, `${a.outcome}${a.labels.length ? `: ${a.labels.join(", ")}` : ""} (${ms})`),
    );
    if (!quoted) this.box.append(line("heard", `heard “${a.transcript}”`));
    if (a.question) {
      const q = this.asking(a.question.id);
      (q.firstChild as HTMLElement).textContent = a.question.line;
      this.box.append(q);
    } else if (a.reason) this.box.append(line("reason", a.reason));
    if (a.notes.length) {
      // how the speech was read: names dropped as talk, rescored, the second model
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

  fail(e: Error): void {
    this.box.replaceChildren(line("error", e.message));
    if (e instanceof ApiError && e.status === 401) this.onUnauthorized();
  }
}
