// The two answer sheets of the paper's study, as forms a participant fills in on the page: SUS's
// ten statements (1 strongly disagree - 5 strongly agree) and NASA-TLX's six subscales (0-100 in
// steps of 5). Plain form controls: large, labelled, and usable by keyboard.

export type Instrument = "sus" | "nasa-tlx";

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
export const TLX_PAIRS: [number, number][] = TLX_KEYS.flatMap((_, a) => TLX_KEYS.slice(a + 1).map((__, k) => [a, a + 1 + k] as [number, number]));

/** What a filled sheet sends: the answers, and for a weighted TLX the subscale chosen in each pair. */
export interface Filled { answers: number[]; pairs?: string[] }

/** The form's fields for ``instrument``, appended to ``form``; the function returned reads them
 * back (null while a required answer is missing). */
export function sheet(form: HTMLElement, instrument: Instrument): () => Filled | null {
  form.replaceChildren();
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
        const input = Object.assign(document.createElement("input"), { type: "radio", name: `sus-${i}`, value: String(v), required: true });
        if (v === 1 || v === 5) input.setAttribute("aria-label", `${v}, strongly ${v === 1 ? "disagree" : "agree"}`);
        label.append(input, ` ${v}`);
        set.append(label);
      }
      form.append(set);
    });
    return () => {
      const got = SUS_ITEMS.map((_, i) => form.querySelector<HTMLInputElement>(`input[name="sus-${i}"]:checked`)?.value);
      return got.every((v) => v !== undefined) ? { answers: got.map(Number) } : null;
    };
  }
  TLX_SUBSCALES.forEach(([name, question], i) => {
    const label = document.createElement("label");
    label.className = "tlx";
    const out = document.createElement("output");
    const input = Object.assign(document.createElement("input"), { type: "range", min: "0", max: "100", step: "5", value: "50", name: `tlx-${i}` });
    input.setAttribute("aria-label", `${name}: ${question}`);
    out.textContent = input.value;
    input.addEventListener("input", () => { out.textContent = input.value; });
    label.append(`${name} — ${question} `, input, out);
    form.append(label);
  });
  // optional: the weights, from "which counted more for this task?" over every pair
  const weighted = document.createElement("label");
  const check = Object.assign(document.createElement("input"), { type: "checkbox", id: "tlx-weighted" });
  weighted.append(check, " weighted: also compare the subscales two at a time (15 choices)");
  const pairs = document.createElement("div");
  pairs.hidden = true;
  TLX_PAIRS.forEach(([a, b], k) => {
    const set = document.createElement("fieldset");
    const legend = document.createElement("legend");
    legend.textContent = `${k + 1}. Which counted more for this task?`;
    set.append(legend);
    for (const s of [a, b]) {
      const label = document.createElement("label");
      label.append(Object.assign(document.createElement("input"), { type: "radio", name: `pair-${k}`, value: TLX_KEYS[s] }), ` ${TLX_SUBSCALES[s][0]}`);
      set.append(label);
    }
    pairs.append(set);
  });
  check.addEventListener("change", () => { pairs.hidden = !check.checked; });
  form.append(weighted, pairs);
  return () => {
    const answers = TLX_SUBSCALES.map((_, i) => Number(form.querySelector<HTMLInputElement>(`input[name="tlx-${i}"]`)!.value));
    if (!check.checked) return { answers };
    const chosen = TLX_PAIRS.map((_, k) => form.querySelector<HTMLInputElement>(`input[name="pair-${k}"]:checked`)?.value);
    return chosen.every((v) => v !== undefined) ? { answers, pairs: chosen as string[] } : null;
  };
}
