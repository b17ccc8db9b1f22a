"""A study's report as files: CSV files a statistics package reads, box plots like the paper's, and
one HTML page that puts them together with the paper's own figures beside the study's. The
numbers are the domain's (domain/report.py); this adapter only writes them. matplotlib is
imported when figures are drawn, not before."""

from __future__ import annotations

import csv
import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..domain.report import (
    BREAKDOWN,
    FIGURES,
    METRICS,
    PARTICIPANT_COLUMNS,
    SCALES,
    Allocation,
    Report,
    TestRow,
    TrialRow,
    as_nan,
    items,
    mark,
    participants,
    scheme,
)
from ..domain.statistics import PAPER, p_text, significance


def _allocation_csv(out: Path, a: Allocation) -> Path:
    return _write(
        out / "allocation.csv",
        ["seed", "participant", "slot", "order", "withdrawn"],
        [[a.seed, code, slot, " > ".join(order), withdrawn] for code, slot, order, withdrawn in a.participants],
    )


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


def _commands(out: Path, trials: Sequence[TrialRow]) -> list[Path]:
    """commands.csv (every spoken command of every trial) and time_breakdown.csv (each trial's
    commands summed, the paper's Table V per trial)."""
    commands = _write(
        out / "commands.csv",
        ["participant", "condition", "stage", "order", "k", "mode", "outcome", "transcript", "reason", "labels"]
        + ["voice_s", "voice_heard_s", "stt_s", "extract_s", "clustering_s", "server_s", "ahead_s"],
        [
            [t.participant, t.condition, t.stage, t.order, k, c.mode, c.outcome, c.transcript, c.reason or ""]
            + ["|".join(c.labels)]
            + (
                [c.timing.voice_s, as_nan(c.timing.voice_heard_s), c.timing.stt_s, c.timing.extract_s]
                + [c.timing.clustering_s, c.timing.total_s, c.timing.ahead_s]
                if c.timing
                else [""] * 7
            )
            for t in trials
            for k, c in enumerate(t.commands, start=1)
        ],
    )
    breakdown = _write(
        out / "time_breakdown.csv",
        ["participant", "condition", "stage", "order", "commands", *BREAKDOWN],
        [
            [t.participant, t.condition, t.stage, t.order, b.commands, b.voice_s, as_nan(b.voice_heard_s), b.stt_s]
            + [b.extract_s, b.clustering_s, b.generation_s, b.server_s, b.ahead_s]
            for t in trials
            if (b := t.metrics.breakdown) is not None
        ],
    )
    return [commands, breakdown]


def _test_cells(r: TestRow) -> list[object]:
    head: list[object] = [r.stage, r.metric, r.first, r.second, r.pairs, r.differ]
    t = r.test
    if t is None:
        return head + [""] * 11 + ["nothing to test: fewer than 3 pairs, or fewer than 2 that differ"]
    tail: list[object] = [t.shapiro_w, t.shapiro_p, t.procedure.value, t.statistic, t.df, t.p, r.p_holm, t.z]
    return head + tail + [t.effect, t.effect_name, t.effect_n, PAPER.describe()]


def write(out: Path, report: Report) -> list[Path]:
    """Writes the report's files into ``out`` and returns them."""
    out.mkdir(parents=True, exist_ok=True)
    r = report
    trials, practice, sheets = r.trials, r.practice, r.sheets
    written = [] if r.allocation is None else [_allocation_csv(out, r.allocation)]
    written += [
        _write(
            out / "trials.csv",
            ["participant", "condition", "stage", "order", "generation_s", "completion_s", "adds", "edits", "undos"]
            + ["deletes", "ignored", "refused"]
            + ["location_error_mean_m", "location_error_max_m", "rotation_error_mean_deg", "rotation_error_max_deg"]
            + ["missing", "extra"],
            [
                [t.participant, t.condition, t.stage, t.order, as_nan(m.generation_s), m.duration_s, m.adds, m.edits]
                + [m.undos, m.deletes, m.ignored, m.refused]
                + [as_nan(m.location_error_mean), max(m.location_errors, default=math.nan)]
                + [as_nan(m.rotation_error_mean), max(m.rotation_errors, default=math.nan), m.missing, m.extra]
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
                [s.participant, s.condition, s.instrument.value, scheme(s), s.score]
                + [as_nan(get(s)) for _, get in SCALES.values()]
                for s in sheets
            ],
        ),
        _write(out / "participants.csv", ["participant", *PARTICIPANT_COLUMNS], participants(r.conditions, sheets)),
        _write(
            out / "questionnaire_items.csv",
            ["participant", "condition", "instrument", "item", "answer"],
            [
                [s.participant, s.condition, s.instrument.value, item, answer]
                for s in sheets
                for item, answer in items(s)
            ],
        ),
    ]
    written += _commands(out, trials)
    written.append(
        _write(
            out / "summary.csv",
            ["stage", "condition", "metric", "n", "mean", "sd", "median", "q1", "q3", "iqr"],
            [[st, c, k, s.n, s.mean, s.sd, s.median, s.q1, s.q3, s.iqr] for st, c, k, s in r.summaries],
        )
    )
    written.append(
        _write(
            out / "tests.csv",
            ["stage", "metric", "first", "second", "pairs", "pairs_differing", "shapiro_w", "shapiro_p"]
            + ["procedure", "statistic", "df", "p", "p_holm", "z", "effect", "effect_size", "effect_n", "conventions"],
            [_test_cells(t) for t in r.tests],
        )
    )
    figures = _figures(out, r)
    written += figures
    written.append(_html(out, r, figures))
    return written


def _figures(out: Path, report: Report) -> list[Path]:
    # a Figure of its own, not pyplot's: no global state, so two reports may be drawn at once (the
    # API draws them on its worker threads), and no display is looked for
    from matplotlib.figure import Figure

    conditions, stages, last, sheets, tests, paper = (
        report.conditions,
        report.stages,
        report.last,
        report.sheets,
        report.tests,
        report.paper,
    )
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
        for k, sign in enumerate(marks):  # a bracket over the pair, as the paper's figures mark them
            if not sign:
                continue
            a, b, y = 2 * k + 1, 2 * k + 2, top + 0.06 * span
            ax.plot([a, a, b, b], [y, y + 0.03 * span, y + 0.03 * span, y], color="black", linewidth=0.8)
            ax.text((a + b) / 2, y + 0.04 * span, sign, ha="center", va="bottom", fontsize=9)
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
        marks = [mark(tests, stage, key) for stage in stages] if pairs else []
        means = [(paper or {}).get(stage, {}).get(key, {}).get(c) for stage in stages for c in conditions]
        boxes(key, label, groups, marks, means)
    for key, (label, scale) in SCALES.items():
        groups = [
            (c, [given for s in sheets if s.condition == c if (given := scale(s)) is not None]) for c in conditions
        ]
        if not any(g for _, g in groups):
            continue  # no sheet has this scale (a study without weighted TLX sheets)
        marks = [mark(tests, "", key)] if len(conditions) == 2 else []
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


def _html(out: Path, report: Report, figures: list[Path]) -> Path:
    e = html.escape
    name, conditions, stages, summaries, tests, paper = (
        report.name,
        report.conditions,
        report.stages,
        report.summaries,
        report.tests,
        report.paper,
    )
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
    parts += _breakdown_html(conditions, stages, report.last, paper)
    parts.append("<h2>Figures</h2>")
    parts += [f'<img src="{e(p.name)}" alt="{e(p.stem)}">' for p in figures if p.suffix == ".svg"]
    parts.append(
        "<p>Data: trials.csv, targets.csv, commands.csv, time_breakdown.csv, questionnaires.csv,"
        " questionnaire_items.csv, summary.csv, tests.csv.</p></html>"
    )
    path = out / "report.html"
    path.write_text("\n".join(parts))
    return path
