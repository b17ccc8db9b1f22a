"""A study's report: CSV files a statistics package reads, box plots like the paper's, and one HTML
page that puts them together with the paper's own figures beside the study's.

Everything here is computed from typed rows (a trial's metrics, a sheet's score); where the rows
come from is the caller's business. matplotlib is imported when figures are drawn, not before.
"""

from __future__ import annotations

import csv
import html
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..domain.questionnaires import PER_PARTICIPANT, TLX_PAIRS, TLX_SUBSCALES, Instrument, item_names
from ..domain.state import HeardCommand
from ..domain.statistics import PAPER, PairedTest, Summary, differences, holm, p_text, paired, significance, summary
from ..domain.study import TrialMetrics


@dataclass(frozen=True, slots=True)
class TrialRow:
    participant: str
    condition: str
    stage: str
    order: int  # which of the participant's conditions this was, from 1
    metrics: TrialMetrics
    commands: tuple[HeardCommand, ...] = ()  # what was said, in order
    practice: bool = False  # a practice round: listed in practice.csv, in no statistic


@dataclass(frozen=True, slots=True)
class SheetRow:
    """A participant's current sheet of one instrument after one condition (a sheet entered
    again replaces the earlier one here; the log keeps both)."""

    participant: str
    condition: str
    instrument: Instrument
    score: float
    raw: float | None = None  # a weighted NASA-TLX's unweighted mean
    answers: tuple[int, ...] = ()  # the items, in the instrument's order
    pairs: tuple[str, ...] = ()  # a weighted NASA-TLX's 15 choices
    text: str = ""  # the overall questionnaire's free answer

    @property
    def weighted(self) -> bool:
        return self.instrument is Instrument.NASA_TLX and bool(self.pairs)


# The questionnaire scales the report gives, each from the sheets that have it: SUS; the raw
# NASA-TLX (every TLX sheet has it: the weighted ones carry it too); the weighted NASA-TLX (the
# sheets with pairwise choices only). Raw and weighted are never mixed in one column.
SCALES: dict[str, tuple[str, Callable[[SheetRow], float | None]]] = {
    "sus": ("SUS score", lambda s: s.score if s.instrument is Instrument.SUS else None),
    "nasa-tlx-raw": (
        "NASA-TLX, raw (mean of the six)",
        lambda s: (s.raw if s.weighted else s.score) if s.instrument is Instrument.NASA_TLX else None,
    ),
    "nasa-tlx-weighted": ("NASA-TLX, weighted (15 pairwise choices)", lambda s: s.score if s.weighted else None),
}


@dataclass(frozen=True, slots=True)
class Allocation:
    """How the participants' condition orders were allocated: the seed, and each one's slot."""

    seed: int | None  # None: the balanced square's rows in turn (a study from before seeds)
    participants: tuple[tuple[str, int | None, tuple[str, ...], bool], ...]  # code, slot, order, withdrawn


def _allocation_csv(out: Path, a: Allocation) -> Path:
    return _write(
        out / "allocation.csv",
        ["seed", "participant", "slot", "order", "withdrawn"],
        [[a.seed, code, slot, " > ".join(order), withdrawn] for code, slot, order, withdrawn in a.participants],
    )


def _nan(x: float | None) -> float:
    """A figure no target gave, as the statistics take it (left out) and the CSV writes it (empty)."""
    return math.nan if x is None else x


# what summary.csv, tests.csv and the figures report of each trial; "actions" is the paper's count
METRICS: dict[str, tuple[str, Callable[[TrialMetrics], float]]] = {
    "generation_s": ("time to generate all beacons: voice + processing (s)", lambda m: _nan(m.generation_s)),
    "completion_s": ("completion time, trial start to end (s)", lambda m: m.duration_s),
    "actions": ("Add and Edit actions", lambda m: m.adds + m.edits),
    "adds": ("Add actions", lambda m: m.adds),
    "edits": ("Edit actions", lambda m: m.edits),
    "undos": ("undos", lambda m: m.undos),
    "ignored": ("commands ignored", lambda m: m.ignored),
    "location_error_m": ("location error, mean over targets (m)", lambda m: _nan(m.location_error_mean)),
    "rotation_error_deg": ("rotation error, mean over targets (°)", lambda m: _nan(m.rotation_error_mean)),
    "missing": ("targets without a beacon", lambda m: m.missing),
    "extra": ("beacons beyond the targets", lambda m: m.extra),
}
FIGURES = ("generation_s", "completion_s", "actions", "location_error_m", "rotation_error_deg")
# the step a measure moves in, to which paired differences are rounded before ranking (None:
# continuous; only float noise is rounded away)
RESOLUTION: dict[str, float | None] = {
    "generation_s": None,
    "completion_s": None,
    "location_error_m": None,
    "rotation_error_deg": None,
    "sus": 2.5,  # ten items, 2.5 points each
    "nasa-tlx-raw": 5 / 6,  # the mean of six ratings in steps of 5
    "nasa-tlx-weighted": 1 / 3,  # ratings in steps of 5 times whole weights, over 15
}


def _fmt(x: float | int | None) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _write(path: Path, header: Sequence[str], rows: Sequence[Sequence[object]]) -> Path:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([_fmt(v) if isinstance(v, (float, int)) and not isinstance(v, bool) else v for v in r])
    return path


def _last_per(trials: Sequence[TrialRow]) -> dict[tuple[str, str, str], TrialRow]:
    """A stage repeated after a fault counts once: its last trial."""
    return {(t.participant, t.condition, t.stage): t for t in trials}


def _paired(values: dict[tuple[str, str], float], first: str, second: str) -> tuple[list[float], list[float]]:
    people = sorted({p for p, c in values if c == first} & {p for p, c in values if c == second})
    pairs = [(values[p, first], values[p, second]) for p in people]
    pairs = [(a, b) for a, b in pairs if not (math.isnan(a) or math.isnan(b))]
    return [a for a, _ in pairs], [b for _, b in pairs]


@dataclass(frozen=True, slots=True)
class TestRow:
    stage: str  # "" for a questionnaire
    metric: str
    first: str
    second: str
    test: PairedTest | None
    pairs: int = 0  # participants with both conditions (tested or not)
    differ: int = 0  # of them, those whose values differ at the measure's resolution
    p_holm: float | None = None


BREAKDOWN = ("voice_s", "voice_heard_s", "stt_s", "extract_s", "clustering_s", "generation_s", "server_s")


def _commands(out: Path, trials: Sequence[TrialRow]) -> list[Path]:
    """commands.csv (every spoken command of every trial) and time_breakdown.csv (each trial's
    commands summed, the paper's Table V per trial)."""
    commands = _write(
        out / "commands.csv",
        ["participant", "condition", "stage", "order", "k", "mode", "outcome", "transcript", "reason", "labels"]
        + ["voice_s", "voice_heard_s", "stt_s", "extract_s", "clustering_s", "server_s"],
        [
            [t.participant, t.condition, t.stage, t.order, k, c.mode, c.outcome, c.transcript, c.reason or ""]
            + ["|".join(c.labels)]
            + (
                [c.timing.voice_s, _nan(c.timing.voice_heard_s), c.timing.stt_s, c.timing.extract_s]
                + [c.timing.clustering_s, c.timing.total_s]
                if c.timing
                else [""] * 6
            )
            for t in trials
            for k, c in enumerate(t.commands, start=1)
        ],
    )
    breakdown = _write(
        out / "time_breakdown.csv",
        ["participant", "condition", "stage", "order", "commands", *BREAKDOWN],
        [
            [t.participant, t.condition, t.stage, t.order, b.commands, b.voice_s, _nan(b.voice_heard_s), b.stt_s]
            + [b.extract_s, b.clustering_s, b.generation_s, b.server_s]
            for t in trials
            if (b := t.metrics.breakdown) is not None
        ],
    )
    return [commands, breakdown]


def _participants_csv(out: Path, conditions: Sequence[str], sheets: Sequence[SheetRow]) -> Path:
    """Who took part, as the paper reports them (age, prior experience with ROS and VR/AR/MR), and
    the method each preferred at the end, and why: one row per participant who answered either."""
    people: dict[str, dict[str, object]] = {}
    for s in sheets:
        if s.instrument is Instrument.DEMOGRAPHICS:
            age, ros, xr = s.answers
            people.setdefault(s.participant, {}).update(age=age, ros_experience=ros, xr_experience=xr)
        elif s.instrument is Instrument.OVERALL:
            people.setdefault(s.participant, {}).update(preferred=conditions[s.answers[0]], why=s.text)
    columns = ["age", "ros_experience", "xr_experience", "preferred", "why"]
    rows = [[code, *(row.get(c, "") for c in columns)] for code, row in sorted(people.items())]
    return _write(out / "participants.csv", ["participant", *columns], rows)


def _scheme(s: SheetRow) -> str:
    match s.instrument:
        case Instrument.SUS:
            return "SUS (Brooke 1996)"
        case Instrument.NASA_TLX:
            return "NASA-TLX weighted (Hart & Staveland 1988)" if s.weighted else "NASA-TLX raw"
    return f"{s.instrument.value} (no score)"


def _items(s: SheetRow) -> list[tuple[str, object]]:
    """A sheet's items as (name, answer): SUS 1-10, the TLX's subscales, and its pairwise choices."""
    if s.instrument is Instrument.SUS:
        return [(str(k), a) for k, a in enumerate(s.answers, start=1)]
    if s.instrument in PER_PARTICIPANT:
        return list(zip(item_names(s.instrument), s.answers, strict=False))
    rated = list(zip(TLX_SUBSCALES, s.answers, strict=False))
    chose = [(f"{a} vs {b}", c) for (a, b), c in zip(TLX_PAIRS, s.pairs, strict=False)]
    return [*rated, *chose]


def _test(
    stage: str, metric: str, first: str, second: str, values: dict[tuple[str, str], float], resolution: float | None
) -> TestRow:
    a, b = _paired(values, first, second)
    differ = sum(x != 0 for x in differences(a, b, resolution))
    return TestRow(stage, metric, first, second, paired(a, b, resolution), len(a), differ)


def _test_cells(r: TestRow) -> list[object]:
    head: list[object] = [r.stage, r.metric, r.first, r.second, r.pairs, r.differ]
    t = r.test
    if t is None:
        return head + [""] * 11 + ["nothing to test: fewer than 3 pairs, or fewer than 2 that differ"]
    tail: list[object] = [t.shapiro_w, t.shapiro_p, t.procedure.value, t.statistic, t.df, t.p, r.p_holm, t.z]
    return head + tail + [t.effect, t.effect_name, t.effect_n, PAPER.describe()]


def write_report(
    out: Path,
    name: str,
    conditions: Sequence[str],
    stages: Sequence[str],
    trials: Sequence[TrialRow],
    sheets: Sequence[SheetRow],
    paper: dict[str, Any] | None = None,
    allocation: Allocation | None = None,
) -> list[Path]:
    """Writes the report's files into ``out`` and returns them. The paired tests compare the first
    two ``conditions`` over the participants who did both. Practice rounds are listed apart
    (practice.csv) and counted nowhere else."""
    out.mkdir(parents=True, exist_ok=True)
    practice = [t for t in trials if t.practice]
    trials = [t for t in trials if not t.practice]
    last = _last_per(trials)
    written = [] if allocation is None else [_allocation_csv(out, allocation)]
    written += [
        _write(
            out / "trials.csv",
            ["participant", "condition", "stage", "order", "generation_s", "completion_s", "adds", "edits", "undos"]
            + ["deletes", "ignored", "refused"]
            + ["location_error_mean_m", "location_error_max_m", "rotation_error_mean_deg", "rotation_error_max_deg"]
            + ["missing", "extra"],
            [
                [t.participant, t.condition, t.stage, t.order, _nan(m.generation_s), m.duration_s, m.adds, m.edits]
                + [m.undos, m.deletes, m.ignored, m.refused]
                + [_nan(m.location_error_mean), max(m.location_errors, default=math.nan)]
                + [_nan(m.rotation_error_mean), max(m.rotation_errors, default=math.nan), m.missing, m.extra]
                for t in trials
                for m in [t.metrics]
            ],
        ),
        _write(
            out / "practice.csv",
            ["participant", "condition", "stage", "completion_s", "adds", "edits", "ignored", "refused", "commands"],
            [
                [t.participant, t.condition, t.stage, t.metrics.duration_s, t.metrics.adds, t.metrics.edits]
                + [t.metrics.ignored, t.metrics.refused, len(t.commands)]
                for t in practice
            ],
        ),
        _write(
            out / "targets.csv",
            ["participant", "condition", "stage", "target", "beacon_id", "location_error_m", "rotation_error_deg"],
            [
                [t.participant, t.condition, t.stage, r.target + 1, r.beacon_id or "", r.location_error_m]
                + [r.rotation_error_deg]
                for t in trials
                for r in t.metrics.targets
            ],
        ),
        _write(
            out / "questionnaires.csv",
            ["participant", "condition", "instrument", "scheme", "score", "sus", "nasa_tlx_raw", "nasa_tlx_weighted"],
            [
                [s.participant, s.condition, s.instrument.value, _scheme(s), s.score]
                + [_nan(get(s)) for _, get in SCALES.values()]
                for s in sheets
            ],
        ),
        _participants_csv(out, conditions, sheets),
        _write(
            out / "questionnaire_items.csv",
            ["participant", "condition", "instrument", "item", "answer"],
            [
                [s.participant, s.condition, s.instrument.value, item, answer]
                for s in sheets
                for item, answer in _items(s)
            ],
        ),
    ]
    written += _commands(out, trials)
    summaries: list[tuple[str, str, str, Summary]] = []
    for stage in stages:
        for condition in conditions:
            rows = [t.metrics for (p, c, s), t in last.items() if c == condition and s == stage]
            for key, (_, get) in METRICS.items():
                summaries.append((stage, condition, key, summary([v for m in rows if not math.isnan(v := get(m))])))
    for key, (_, scale) in SCALES.items():
        for condition in conditions:
            scores = [given for s in sheets if s.condition == condition if (given := scale(s)) is not None]
            summaries.append(("", condition, key, summary(scores)))
    written.append(
        _write(
            out / "summary.csv",
            ["stage", "condition", "metric", "n", "mean", "sd", "median", "q1", "q3", "iqr"],
            [[st, c, k, s.n, s.mean, s.sd, s.median, s.q1, s.q3, s.iqr] for st, c, k, s in summaries],
        )
    )
    tests: list[TestRow] = []
    if len(conditions) >= 2:
        first, second = conditions[0], conditions[1]
        for stage in stages:
            for key, (_, get) in METRICS.items():
                values = {(p, c): get(t.metrics) for (p, c, s), t in last.items() if s == stage}
                tests.append(_test(stage, key, first, second, values, RESOLUTION.get(key, 1.0)))
        for key, (_, scale) in SCALES.items():
            values = {(s.participant, s.condition): given for s in sheets if (given := scale(s)) is not None}
            tests.append(_test("", key, first, second, values, RESOLUTION[key]))
    adjusted = holm([r.test.p if r.test else None for r in tests])
    tests = [replace(r, p_holm=a) for r, a in zip(tests, adjusted, strict=True)]
    written.append(
        _write(
            out / "tests.csv",
            ["stage", "metric", "first", "second", "pairs", "pairs_differing", "shapiro_w", "shapiro_p"]
            + ["procedure", "statistic", "df", "p", "p_holm", "z", "effect", "effect_size", "effect_n", "conventions"],
            [_test_cells(r) for r in tests],
        )
    )
    figures = _figures(out, conditions, stages, last, sheets, tests, paper)
    written += figures
    breakdown = _breakdown_html(conditions, stages, last, paper)
    written.append(_html(out, name, conditions, stages, summaries, tests, figures, paper, breakdown))
    return written


def _figures(
    out: Path,
    conditions: Sequence[str],
    stages: Sequence[str],
    last: dict[tuple[str, str, str], TrialRow],
    sheets: Sequence[SheetRow],
    tests: Sequence[TestRow] = (),
    paper: dict[str, Any] | None = None,
) -> list[Path]:
    # a Figure of its own, not pyplot's: no global state, so two reports may be drawn at once (the
    # API draws them on its worker threads), and no display is looked for
    from matplotlib.figure import Figure

    paths: list[Path] = []

    def boxes(
        stem: str, title: str, groups: list[tuple[str, list[float]]], marks: list[str], given: list[float | None]
    ) -> None:
        """``marks``: for each pair of boxes (the two conditions side by side), its significance;
        ``given``: the paper's mean for each box (None: it gave none), drawn beside ours."""
        fig = Figure(figsize=(4.8, 3.4), layout="constrained")
        ax = fig.add_subplot()
        ax.boxplot([g for _, g in groups], tick_labels=[n for n, _ in groups])
        ax.set_title(title, fontsize=10)
        spots = [(k + 1, m) for k, m in enumerate(given) if m is not None]
        if spots:
            xs, ys = zip(*spots, strict=True)
            ax.scatter(xs, ys, marker="D", color="tab:red", s=18, zorder=3, label="the paper's mean")
            ax.legend(fontsize=7, loc="best")
        values = [v for _, g in groups for v in g] + [m for m in given if m is not None]
        top = max(values, default=1.0)
        span = (top - min(values, default=0.0)) or 1.0
        for k, mark in enumerate(marks):  # a bracket over the pair, as the paper's figures mark them
            if not mark:
                continue
            a, b, y = 2 * k + 1, 2 * k + 2, top + 0.06 * span
            ax.plot([a, a, b, b], [y, y + 0.03 * span, y + 0.03 * span, y], color="black", linewidth=0.8)
            ax.text((a + b) / 2, y + 0.04 * span, mark, ha="center", va="bottom", fontsize=9)
        if any(marks):
            ax.set_ylim(top=top + 0.2 * span)
        for suffix in ("png", "svg"):
            path = out / f"{stem}.{suffix}"
            fig.savefig(path, dpi=120)
            paths.append(path)

    for key in FIGURES:
        label, get = METRICS[key]
        groups = [
            (
                f"{stage}\n{c}",
                [v for (p, cc, s), t in last.items() if cc == c and s == stage if not math.isnan(v := get(t.metrics))],
            )
            for stage in stages
            for c in conditions
        ]
        pairs = len(conditions) == 2
        marks = [_mark(tests, stage, key) for stage in stages] if pairs else []
        means = [(paper or {}).get(stage, {}).get(key, {}).get(c) for stage in stages for c in conditions]
        boxes(key, label, groups, marks, means)
    for key, (label, scale) in SCALES.items():
        groups = [
            (c, [given for s in sheets if s.condition == c if (given := scale(s)) is not None]) for c in conditions
        ]
        if not any(g for _, g in groups):
            continue  # no sheet has this scale (a study without weighted TLX sheets)
        marks = [_mark(tests, "", key)] if len(conditions) == 2 else []
        # the paper's TLX does not say its scheme: its means stand beside both
        printed = (paper or {}).get("questionnaires", {}).get(key.removesuffix("-raw").removesuffix("-weighted"), {})
        boxes(key, label, groups, marks, [printed.get(c) for c in conditions])
    return paths


def _test_html(row: TestRow | None) -> list[str]:
    """A test's cells as a paper's table prints them: n pairs, which test (Shapiro–Wilk's W, p),
    p to three significant digits, Holm's p, the effect size with its name."""
    t = row.test if row else None
    if row is None or t is None:
        return ["<td></td>"] * 5
    e = html.escape
    statistic = f"t({t.df}) = {t.statistic:.2f}" if t.normal else f"T = {t.statistic:g}, Z = {t.z:.2f}"
    normality = f"W = {t.shapiro_w:.3f}, p = {p_text(t.shapiro_p)}" if not math.isnan(t.shapiro_w) else "constant"
    return [
        f"<td>{t.n}</td>",
        f"<td>{e(t.procedure.value)}: {e(statistic)} (Shapiro–Wilk {e(normality)})</td>",
        f"<td>{e(p_text(t.p))} {e(significance(t.p))}</td>",
        f"<td>{e(p_text(row.p_holm))}</td>",
        f"<td>{e(t.effect_name)} = {t.effect:.3f}</td>",
    ]


def _breakdown_html(
    conditions: Sequence[str],
    stages: Sequence[str],
    last: dict[tuple[str, str, str], TrialRow],
    paper: dict[str, Any] | None,
) -> list[str]:
    """The paper's Table V: each trial's spoken commands summed, averaged per stage and condition."""
    e = html.escape
    steps = (
        ("voice", "voice_s"),
        ("STT", "stt_s"),
        ("extraction (the paper's LLM)", "extract_s"),
        ("clustering", "clustering_s"),
        ("overall", "generation_s"),
    )
    given = (paper or {}).get("time_breakdown", {})
    parts = ["<h2>Time breakdown (s, the paper's Table V)</h2><table><tr><th>stage</th><th>condition (trials)</th>"]
    parts += [f"<th>{e(name)}</th>" for name, _ in steps]
    parts.append("</tr>")
    for stage in stages:
        for c in conditions:
            rows = [b for (_, cc, s), t in last.items() if cc == c and s == stage if (b := t.metrics.breakdown)]
            if not rows:
                continue
            cells = [f"<td>{e(stage)}</td><td>{e(c)} ({len(rows)})</td>"]
            cells += [f"<td>{sum(getattr(b, key) for b in rows) / len(rows):.2f}</td>" for _, key in steps]
            parts.append("<tr>" + "".join(cells) + "</tr>")
        if stage in given:
            cells = [f"<td>{e(stage)}</td><td>paper: MRPoS</td>"]
            cells += [f"<td>{given[stage].get(key, ''):.2f}</td>" for _, key in steps]
            parts.append("<tr>" + "".join(cells) + "</tr>")
    parts.append("</table>")
    return parts


def _mark(tests: Sequence[TestRow], stage: str, metric: str) -> str:
    t = next((r.test for r in tests if r.stage == stage and r.metric == metric), None)
    return significance(t.p) if t else ""


def _html(
    out: Path,
    name: str,
    conditions: Sequence[str],
    stages: Sequence[str],
    summaries: list[tuple[str, str, str, Summary]],
    tests: list[TestRow],
    figures: list[Path],
    paper: dict[str, Any] | None,
    breakdown: list[str],
) -> Path:
    e = html.escape
    mean = {(st, c, k): s for st, c, k, s in summaries}
    parts = [
        "<!doctype html><html lang=en><meta charset=utf-8>",
        f"<title>{e(name)}: study report</title>",
        "<style>body{font:14px system-ui,sans-serif;margin:2em;max-width:70em}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .6em;text-align:right}"
        "th:first-child,td:first-child{text-align:left}img{max-width:32em}</style>",
        f"<h1>{e(name)}</h1>",
        "<p>Means of each metric per stage and condition (the study's), with the paper's where it gave one,"
        " and the paper's paired procedure over the participants who did both conditions.</p>",
        f"<p>Conventions: {e(PAPER.describe())}. * p &lt; 0.05, ** p &lt; 0.01, *** p &lt; 0.001.</p>",
    ]
    for stage in stages:
        parts.append(f"<h2>{e(stage)}</h2><table><tr><th>metric</th>")
        parts += [f"<th>{e(c)} (n)</th>" for c in conditions]
        parts += [f"<th>paper: {e(c)}</th>" for c in conditions if paper]
        parts.append("<th>pairs</th><th>test</th><th>p</th><th>p (Holm)</th><th>effect</th></tr>")
        for key, (label, _) in METRICS.items():
            cells = [f"<td>{e(label)}</td>"]
            for c in conditions:
                s = mean[(stage, c, key)]
                cells.append(f"<td>{_fmt(round(s.mean, 3) if s.n else None)} ({s.n})</td>")
            if paper:
                given = paper.get(stage, {}).get(key, {})
                cells += [f"<td>{_fmt(given.get(c))}</td>" for c in conditions]
            cells += _test_html(next(r for r in tests if r.stage == stage and r.metric == key) if tests else None)
            parts.append("<tr>" + "".join(cells) + "</tr>")
        parts.append("</table>")
    parts.append("<h2>Questionnaires</h2><table><tr><th>instrument</th>")
    parts += [f"<th>{e(c)} (n)</th>" for c in conditions]
    parts.append("<th>pairs</th><th>test</th><th>p</th><th>p (Holm)</th><th>effect</th>")
    parts.append(("<th>paper</th>" if paper else "") + "</tr>")
    for key, (label, _) in SCALES.items():
        cells = [f"<td>{e(label)}</td>"]
        for c in conditions:
            s = mean[("", c, key)]
            cells.append(f"<td>{_fmt(round(s.mean, 2) if s.n else None)} ({s.n})</td>")
        cells += _test_html(next(r for r in tests if r.stage == "" and r.metric == key) if tests else None)
        if paper:
            # the paper's TLX does not say its scheme: its figures stand beside both
            given = paper.get("questionnaires", {}).get(key.removesuffix("-raw").removesuffix("-weighted"), {})
            cells.append(f"<td>{e(', '.join(f'{k} {v}' for k, v in given.items()))}</td>")
        parts.append("<tr>" + "".join(cells) + "</tr>")
    parts.append("</table>")
    parts += breakdown
    parts.append("<h2>Figures</h2>")
    parts += [f'<img src="{e(p.name)}" alt="{e(p.stem)}">' for p in figures if p.suffix == ".svg"]
    parts.append(
        "<p>Data: trials.csv, targets.csv, commands.csv, time_breakdown.csv, questionnaires.csv,"
        " questionnaire_items.csv, summary.csv, tests.csv.</p></html>"
    )
    path = out / "report.html"
    path.write_text("\n".join(parts))
    return path
