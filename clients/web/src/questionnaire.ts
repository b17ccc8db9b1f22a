// The two answer sheets of the paper's study, as forms a participant fills in on the page: SUS's
// ten statements (1 strongly disagree - 5 strongly agree) and NASA-TLX's six subscales (0-100 in
// steps of 5). Plain form controls: large, labelled, and usable by keyboard.

export type Instrument = "sus" | "nasa-tlx" | "demographics" | "overall";

/** How the study asks: its NASA-TLX (weighted: the 15 pairwise choices too; null: the one filling
 * in chooses) and its conditions (the overall questionnaire's choices). */
export interface Asked {
  tlx?: "raw" | "weighted" | null;
  conditions?: string[];
}

// what a participant reads for each condition (the server's names are codes)
export const CONDITION_NAMES: Record<string, string> = {
  mrpos: "Speech and pointing (MRPoS)",
  manual: "By hand (press, drag, release)",
};

// Brooke's wording, with "system" as he wrote it
export const SUS_ITEMS = [
  "I think that I would like to use this system frequently.",
  "I found the system unnecessarily complex.",
  "I thought the system was easy to use.",
  "I think that I would need the support of a technical person to be able to use this system.",
  "I found the various functions in this system were well integrated.",
  "I thought there was too much inconsistency in this system.",
  "I would imagine that most people would learn to use this system very quickly.",
  "I found the system very cumbersome to use.",
  "I felt very confident using the system.",
  "I needed to learn a lot of things before I could get going with this system.",
];

export const TLX_SUBSCALES: [string, string][] = [
  ["Mental demand", "How mentally demanding was the task?"],
  ["Physical demand", "How physically demanding was the task?"],
  ["Temporal demand", "How hurried or rushed was the pace of the task?"],
  ["Performance", "How successful were you in accomplishing what you were asked to do? (0 perfect, 100 failure)"],
  ["Effort", "How hard did you have to work to accomplish your level of performance?"],
  ["Frustration", "How insecure, discouraged, irritated, stressed and annoyed were you?"],
];

// the server's names of the six subscales, and the 15 pairs a weighted TLX asks about, in its order
export const TLX_KEYS = ["mental", "physical", "temporal", "performance", "effort", "frustration"];
export const TLX_PAIRS: [number, number][] = TLX_KEYS.flatMap((_, a) =>
  TLX_KEYS.slice(a + 1).map((__, k) => [a, a + 1 + k] as [number, number]),
);

/** What a filled sheet sends: the answers, for a weighted TLX the subscale chosen in each pair,
 * and the overall questionnaire's free answer. */
export interface Filled {
  answers: number[];
  pairs?: string[];
  text?: string;
}
/** A sheet read back: filled, or the first item still unanswered. */
export type Read = Filled | { missing: string };

/** A participant's own order of the 15 pairs, and for each whether its two sides swap: drawn
 * from their code, so the same participant sees the same sheet again, and no two alike. */
export function pairLayout(code: string): { order: number[]; swapped: boolean[] } {
  let h = 2166136261; // FNV-1a over the code, then a xorshift stream
  for (const ch of code) h = Math.imul(h ^ ch.charCodeAt(0), 16777619) >>> 0;
  const next = () => {
    h ^= h << 13;
    h >>>= 0;
    h ^= h >>> 17;
    h ^= h << 5;
    h >>>= 0;
    return h / 2 ** 32;
  };
  const order = TLX_PAIRS.map((_, k) => k);
  for (let i = order.length - 1; i > 0; i--) {
    const j = Math.floor(next() * (i + 1));
    [order[i], order[j]] = [order[j], order[i]];
  }
  return { order, swapped: TLX_PAIRS.map(() => next() < 0.5) };
}

/** The form's fields for ``instrument``, appended to ``form``; the function returned reads them
 * back. ``participant``: whose sheet (the pairwise choices come in their own order and sides).
 * No answer is given until the participant gives it: a slider left untouched is unanswered. */
export function sheet(form: HTMLElement, instrument: Instrument, participant = "", asked: Asked = {}): () => Read {
  form.replaceChildren();
  if (instrument === "demographics") return demographics(form);
  if (instrument === "overall") return overall(form, asked.conditions ?? ["mrpos", "manual"]);
  if (instrument === "sus") {
    const scale = document.createElement("p");
    scale.className = "hint";
    scale.textContent = "1 = strongly disagree … 5 = strongly agree";
    form.append(scale);
    SUS_ITEMS.forEach((text, i) => {
      const set = document.createElement("fieldset");
      const legend = document.createElement("legend");
      legend.textContent = `${i + 1}. ${text}`;
      set.append(legend);
      for (let v = 1; v <= 5; v++) {
        const label = document.createElement("label");
        const input = Object.assign(document.createElement("input"), {
          type: "radio",
          name: `sus-${i}`,
          value: String(v),
          required: true,
        });
        if (v === 1 || v === 5) input.setAttribute("aria-label", `${v}, strongly ${v === 1 ? "disagree" : "agree"}`);
        label.append(input, ` ${v}`);
        set.append(label);
      }
      form.append(set);
    });
    return () => {
      const got = SUS_ITEMS.map(
        (_, i) => form.querySelector<HTMLInputElement>(`input[name="sus-${i}"]:checked`)?.value,
      );
      const gap = got.findIndex((v) => v === undefined);
      return gap < 0 ? { answers: got.map(Number) } : { missing: `statement ${gap + 1}` };
    };
  }
  TLX_SUBSCALES.forEach(([name, question], i) => {
    const label = document.createElement("label");
    label.className = "tlx";
    const out = document.createElement("output");
    const input = Object.assign(document.createElement("input"), {
      type: "range",
      min: "0",
      max: "100",
      step: "5",
      value: "50",
      name: `tlx-${i}`,
    });
    input.setAttribute("aria-label", `${name}: ${question}`);
    input.classList.add("unanswered"); // the thumb's middle is no answer: only a move is one
    out.textContent = "not answered";
    const answered = () => {
      input.classList.remove("unanswered");
      input.dataset.answered = "1";
      out.textContent = input.value;
    };
    input.addEventListener("input", answered);
    input.addEventListener("change", answered);
    label.append(`${name} — ${question} `, input, out);
    form.append(label);
  });
  // optional: the weights, from "which counted more for this task?" over every pair
  const weighted = document.createElement("label");
  const check = Object.assign(document.createElement("input"), { type: "checkbox", id: "tlx-weighted" });
  weighted.append(check, " weighted: also compare the subscales two at a time (15 choices)");
  const pairs = document.createElement("div");
  pairs.hidden = true;
  const layout = pairLayout(participant);
  layout.order.forEach((k, shown) => {
    const [a, b] = TLX_PAIRS[k];
    const set = document.createElement("fieldset");
    const legend = document.createElement("legend");
    legend.textContent = `${shown + 1}. Which counted more for this task?`;
    set.append(legend);
    for (const s of layout.swapped[k] ? [b, a] : [a, b]) {
      const label = document.createElement("label");
      label.append(
        Object.assign(document.createElement("input"), { type: "radio", name: `pair-${k}`, value: TLX_KEYS[s] }),
        ` ${TLX_SUBSCALES[s][0]}`,
      );
      set.append(label);
    }
    pairs.append(set);
  });
  check.addEventListener("change", () => {
    pairs.hidden = !check.checked;
  });
  // a study that names its TLX asks that one: weighted shows the pairs, raw none
  if (asked.tlx) {
    check.checked = asked.tlx === "weighted";
    pairs.hidden = !check.checked;
    weighted.hidden = true;
  }
  form.append(weighted, pairs);
  return () => {
    const sliders = [...form.querySelectorAll<HTMLInputElement>('input[name^="tlx-"]')]; // the subscales', in order
    const untouched = sliders.findIndex((s) => s.dataset.answered !== "1");
    if (untouched >= 0) return { missing: TLX_SUBSCALES[untouched][0] };
    const answers = sliders.map((s) => Number(s.value));
    if (!check.checked) return { answers };
    // read back in the server's pair order, whatever order and sides they were shown in
    const chosen = TLX_PAIRS.map(
      (_, k) => form.querySelector<HTMLInputElement>(`input[name="pair-${k}"]:checked`)?.value,
    );
    const gap = chosen.findIndex((v) => v === undefined);
    if (gap >= 0) return { missing: `pairwise choice ${layout.order.indexOf(gap) + 1}` };
    return { answers, pairs: chosen as string[] };
  };
}

function choice(name: string, legendText: string, options: [string, string][]): HTMLFieldSetElement {
  const set = document.createElement("fieldset");
  set.append(Object.assign(document.createElement("legend"), { textContent: legendText }));
  for (const [value, text] of options) {
    const label = document.createElement("label");
    label.append(Object.assign(document.createElement("input"), { type: "radio", name, value }), ` ${text}`);
    set.append(label);
  }
  return set;
}

const checked = (form: HTMLElement, name: string) =>
  form.querySelector<HTMLInputElement>(`input[name="${name}"]:checked`)?.value;
const EXPERIENCE: [string, string][] = [
  ["1", "1 none"],
  ["2", "2"],
  ["3", "3"],
  ["4", "4"],
  ["5", "5 expert"],
];

/** Who the participant is, as the paper reports them: age, and prior experience with ROS and with VR/AR/MR. */
function demographics(form: HTMLElement): () => Read {
  const age = Object.assign(document.createElement("input"), {
    type: "number",
    min: "18",
    max: "120",
    step: "1",
    name: "age",
    id: "demo-age",
  });
  const ageLabel = Object.assign(document.createElement("label"), {
    htmlFor: "demo-age",
    textContent: "Your age, in years ",
  });
  form.append(ageLabel, age);
  form.append(choice("ros", "Your experience with ROS (the Robot Operating System) before today", EXPERIENCE));
  form.append(choice("xr", "Your experience with VR, AR or MR headsets before today", EXPERIENCE));
  return () => {
    const years = Number(age.value);
    if (!age.value || !Number.isInteger(years) || years < 18 || years > 120) return { missing: "your age (18 to 120)" };
    const ros = checked(form, "ros"),
      xr = checked(form, "xr");
    if (!ros) return { missing: "your experience with ROS" };
    if (!xr) return { missing: "your experience with VR, AR or MR" };
    return { answers: [years, Number(ros), Number(xr)] };
  };
}

/** At the end: which method the participant preferred, and why (free text). */
function overall(form: HTMLElement, conditions: string[]): () => Read {
  form.append(
    choice(
      "preferred",
      "Which way of placing the robot's goals did you prefer?",
      conditions.map((c, i) => [String(i), CONDITION_NAMES[c] ?? c]),
    ),
  );
  const why = Object.assign(document.createElement("textarea"), {
    id: "overall-why",
    name: "why",
    rows: 4,
    maxLength: 4000,
  });
  form.append(
    Object.assign(document.createElement("label"), { htmlFor: "overall-why", textContent: "Why? (in your own words)" }),
    why,
  );
  return () => {
    const preferred = checked(form, "preferred");
    if (preferred === undefined) return { missing: "the way you preferred" };
    return { answers: [Number(preferred)], text: why.value.trim() };
  };
}
