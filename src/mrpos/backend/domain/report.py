"""A study's report as numbers: the trials and answer sheets as typed rows, and what the paper
computed of them — each metric's summary per stage and condition, and the paired tests (the
paper's procedure, Holm-adjusted). Pure: the files that show them are written by an adapter
(``mrpos.backend.reports``), which the study service is handed."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

from .questionnaires import PER_PARTICIPANT, TLX_PAIRS, TLX_SUBSCALES, Instrument, item_names
from .state import HeardCommand
from .statistics import PairedTest, Summary, differences, holm, paired, significance, summary
from .study import TrialMetrics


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


def as_nan(x: float | None) -> float:
    """A figure no target gave, as the statistics take it (left out) and the CSV writes it (empty)."""
    return math.nan if x is None else x


# what summary.csv, tests.csv and the figures report of each trial; "actions" is the paper's count
METRICS: dict[str, tuple[str, Callable[[TrialMetrics], float]]] = {
    "generation_s": ("time to generate all beacons: voice + processing (s)", lambda m: as_nan(m.generation_s)),
    "completion_s": ("completion time, trial start to end (s)", lambda m: m.duration_s),
    "actions": ("Add and Edit actions", lambda m: m.adds + m.edits),
    "adds": ("Add actions", lambda m: m.adds),
    "edits": ("Edit actions", lambda m: m.edits),
    "undos": ("undos", lambda m: m.undos),
    "ignored": ("commands ignored", lambda m: m.ignored),
    "location_error_m": ("location error, mean over targets (m)", lambda m: as_nan(m.location_error_mean)),
    "rotation_error_deg": ("rotation error, mean over targets (°)", lambda m: as_nan(m.rotation_error_mean)),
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


def last_per(trials: Sequence[TrialRow]) -> dict[tuple[str, str, str], TrialRow]:
    """A stage repeated after a fault counts once: its last trial."""
    return {(t.participant, t.condition, t.stage): t for t in trials}


def paired_values(values: dict[tuple[str, str], float], first: str, second: str) -> tuple[list[float], list[float]]:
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


BREAKDOWN = ("voice_s", "voice_heard_s", "stt_s", "extract_s", "clustering_s", "generation_s", "server_s", "ahead_s")


def scheme(s: SheetRow) -> str:
    match s.instrument:
        case Instrument.SUS:
            return "SUS (Brooke 1996)"
        case Instrument.NASA_TLX:
            return "NASA-TLX weighted (Hart & Staveland 1988)" if s.weighted else "NASA-TLX raw"
    return f"{s.instrument.value} (no score)"


def items(s: SheetRow) -> list[tuple[str, object]]:
    """A sheet's items as (name, answer): SUS 1-10, the TLX's subscales, and its pairwise choices."""
    if s.instrument is Instrument.SUS:
        return [(str(k), a) for k, a in enumerate(s.answers, start=1)]
    if s.instrument in PER_PARTICIPANT:
        return list(zip(item_names(s.instrument), s.answers, strict=False))
    rated = list(zip(TLX_SUBSCALES, s.answers, strict=False))
    chose = [(f"{a} vs {b}", c) for (a, b), c in zip(TLX_PAIRS, s.pairs, strict=False)]
    return [*rated, *chose]


PARTICIPANT_COLUMNS = ("age", "ros_experience", "xr_experience", "preferred", "why")


def participants(conditions: Sequence[str], sheets: Sequence[SheetRow]) -> list[list[object]]:
    """Who took part, as the paper reports them (age, prior experience with ROS and VR/AR/MR), and
    the method each preferred at the end, and why: one row per participant who answered either
    (PARTICIPANT_COLUMNS after the code)."""
    people: dict[str, dict[str, object]] = {}
    for s in sheets:
        if s.instrument is Instrument.DEMOGRAPHICS:
            age, ros, xr = s.answers
            people.setdefault(s.participant, {}).update(age=age, ros_experience=ros, xr_experience=xr)
        elif s.instrument is Instrument.OVERALL:
            people.setdefault(s.participant, {}).update(preferred=conditions[s.answers[0]], why=s.text)
    return [[code, *(row.get(c, "") for c in PARTICIPANT_COLUMNS)] for code, row in sorted(people.items())]


def compare(
    stage: str, metric: str, first: str, second: str, values: dict[tuple[str, str], float], resolution: float | None
) -> TestRow:
    a, b = paired_values(values, first, second)
    differ = sum(x != 0 for x in differences(a, b, resolution))
    return TestRow(stage, metric, first, second, paired(a, b, resolution), len(a), differ)


def mark(tests: Sequence[TestRow], stage: str, metric: str) -> str:
    t = next((r.test for r in tests if r.stage == stage and r.metric == metric), None)
    return significance(t.p) if t else ""


# (stage, condition, metric, its summary); stage "" for a questionnaire's scale
SummaryRow = tuple[str, str, str, Summary]


@dataclass(frozen=True, slots=True)
class Report:
    name: str
    conditions: tuple[str, ...]
    stages: tuple[str, ...]
    trials: tuple[TrialRow, ...]  # scored: practice rounds are apart
    practice: tuple[TrialRow, ...]
    last: dict[tuple[str, str, str], TrialRow]  # (participant, condition, stage): its last trial
    sheets: tuple[SheetRow, ...]
    summaries: tuple[SummaryRow, ...]
    tests: tuple[TestRow, ...]
    paper: dict[str, Any] | None = None  # the paper's own figures, to print beside the study's
    allocation: Allocation | None = None


def report(
    name: str,
    conditions: Sequence[str],
    stages: Sequence[str],
    trials: Sequence[TrialRow],
    sheets: Sequence[SheetRow],
    paper: dict[str, Any] | None = None,
    allocation: Allocation | None = None,
) -> Report:
    """The paired tests compare the first two ``conditions`` over the participants who did both.
    Practice rounds are kept apart and counted in no statistic."""
    practice = [t for t in trials if t.practice]
    trials = [t for t in trials if not t.practice]
    last = last_per(trials)
    summaries: list[SummaryRow] = []
    for stage in stages:
        for condition in conditions:
            rows = [t.metrics for (p, c, s), t in last.items() if c == condition and s == stage]
            for key, (_, get) in METRICS.items():
                summaries.append((stage, condition, key, summary([v for m in rows if not math.isnan(v := get(m))])))
    for key, (_, scale) in SCALES.items():
        for condition in conditions:
            scores = [given for s in sheets if s.condition == condition if (given := scale(s)) is not None]
            summaries.append(("", condition, key, summary(scores)))
    tests: list[TestRow] = []
    if len(conditions) >= 2:
        first, second = conditions[0], conditions[1]
        for stage in stages:
            for key, (_, get) in METRICS.items():
                values = {(p, c): get(t.metrics) for (p, c, s), t in last.items() if s == stage}
                tests.append(compare(stage, key, first, second, values, RESOLUTION.get(key, 1.0)))
        for key, (_, scale) in SCALES.items():
            values = {(s.participant, s.condition): given for s in sheets if (given := scale(s)) is not None}
            tests.append(compare("", key, first, second, values, RESOLUTION[key]))
    adjusted = holm([r.test.p if r.test else None for r in tests])
    tests = [replace(r, p_holm=a) for r, a in zip(tests, adjusted, strict=True)]
    return Report(
        name,
        tuple(conditions),
        tuple(stages),
        tuple(trials),
        tuple(practice),
        last,
        tuple(sheets),
        tuple(summaries),
        tuple(tests),
        paper,
        allocation,
    )


class ReportWriter(Protocol):
    """Writes a report's files into a folder and returns them (the adapter: mrpos.backend.reports)."""

    def __call__(self, out: Path, report: Report) -> list[Path]: ...
