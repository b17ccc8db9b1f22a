"""The report's files, read back: a study of six participants whose every figure is known."""

import csv
import json
import xml.etree.ElementTree as ET
from html.parser import HTMLParser

import pytest

from mrpos.backend import demo
from mrpos.backend.domain.payloads import CommandTiming
from mrpos.backend.domain.questionnaires import TLX_PAIRS, Instrument, nasa_tlx
from mrpos.backend.domain.report import SheetRow, TrialRow, report
from mrpos.backend.domain.state import HeardCommand
from mrpos.backend.domain.statistics import holm, paired
from mrpos.backend.domain.study import CommandBreakdown, TargetResult, TrialMetrics
from mrpos.backend.reports.files import write

PEOPLE = [f"P{k:02d}" for k in range(1, 7)]
PAIRS = tuple(a for a, _ in TLX_PAIRS)  # each pair's first subscale chosen: weights 5, 4, 3, 2, 1, 0


def metrics(time_s, adds, errors, commands=()):
    targets = tuple(TargetResult(i, f"b{i}", loc, rot) for i, (loc, rot) in enumerate(errors))
    b = CommandBreakdown.of(commands)
    return TrialMetrics(time_s, adds, 0, 0, 0, 0, targets, 0, 0, b.generation_s if b else None, b)


def said(k: int) -> tuple[HeardCommand, ...]:
    """One spoken Stage 1 command: voice 4 + 0.1 k s, STT 0.3, extraction 0.8, clustering 0.01."""
    timing = CommandTiming(4.0 + 0.1 * k, 3.8, 0.3, 0.8, 0.01, 1.2, 0.0)
    return (HeardCommand("add", "created", "c1", "make one here facing the tissue box", None, ("tissue box",), timing),)


def study():
    trials, sheets = [], []
    for k, p in enumerate(PEOPLE):
        first, second = ("mrpos", "manual") if k % 2 == 0 else ("manual", "mrpos")
        for order, c in enumerate((first, second), start=1):
            fast = c == "mrpos"
            spoken = said(k) if fast else ()
            m = metrics(5.0 + k if fast else 17.0 + 2 * k, 1, [(0.05, 8.0)], spoken)
            trials.append(TrialRow(p, c, "Stage 1", order, m, spoken))
            errors = [(0.04 + 0.01 * k, 3.0)] * 3
            trials.append(
                TrialRow(p, c, "Stage 2", order, metrics(18.0 + k if fast else 40.0 + k, 1 if fast else 3, errors))
            )
        sheets.append(SheetRow(p, "mrpos", Instrument.SUS, 75.0 + 2.5 * k))  # SUS moves in steps of 2.5
        sheets.append(SheetRow(p, "manual", Instrument.SUS, 70.0 + 5 * k))
        for c, base in (("mrpos", 20), ("manual", 40)):
            ratings = tuple(base + 5 * ((k + j) % 3) for j in range(6))
            tlx = nasa_tlx(ratings, PAIRS)
            sheets.append(SheetRow(p, c, Instrument.NASA_TLX, tlx.score, tlx.raw, ratings, PAIRS))
    # a stage repeated after a fault: only its last trial counts
    trials.append(TrialRow("P01", "mrpos", "Stage 1", 1, metrics(6.5, 2, [(0.07, 9.0)])))
    return trials, sheets


def read(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def test_a_report_writes_what_a_statistics_package_and_a_person_read(tmp_path):
    trials, sheets = study()
    paper = json.loads((demo.ROOM.parent / "paper-study.json").read_text())["paper"]
    files = write(tmp_path, report("pilot", ["manual", "mrpos"], ["Stage 1", "Stage 2"], trials, sheets, paper))
    names = {f.name for f in files}
    assert {"trials.csv", "targets.csv", "questionnaires.csv", "summary.csv", "tests.csv", "report.html"} <= names
    assert {"generation_s.png", "completion_s.svg", "sus.svg", "nasa-tlx-raw.png", "nasa-tlx-weighted.svg"} <= names
    assert {"commands.csv", "time_breakdown.csv"} <= names

    rows = read(tmp_path / "trials.csv")
    assert len(rows) == 25 and rows[-1]["completion_s"] == "6.5" and rows[-1]["location_error_max_m"] == "0.07"
    assert len(read(tmp_path / "targets.csv")) == 12 * 1 + 12 * 3 + 1

    summary = {(r["stage"], r["condition"], r["metric"]): r for r in read(tmp_path / "summary.csv")}
    s1 = summary["Stage 1", "mrpos", "completion_s"]
    # P01's last Stage 1 took 6.5 s; the others 5 + k
    assert int(s1["n"]) == 6 and float(s1["mean"]) == pytest.approx((6.5 + 6 + 7 + 8 + 9 + 10) / 6)
    assert float(summary["Stage 2", "manual", "actions"]["mean"]) == 3.0
    assert float(summary["", "mrpos", "sus"]["mean"]) == pytest.approx(81.25)

    rows = read(tmp_path / "tests.csv")
    tests = {(r["stage"], r["metric"]): r for r in rows}
    t = tests["Stage 1", "completion_s"]
    manual = [17.0 + 2 * k for k in range(6)]
    mrpos = [6.5, 6, 7, 8, 9, 10]
    expected = paired(manual, mrpos)
    assert expected is not None
    assert (t["first"], t["second"], int(t["pairs"]), int(t["pairs_differing"])) == ("manual", "mrpos", 6, 6)
    assert t["procedure"] == expected.procedure.value and float(t["shapiro_p"]) == pytest.approx(expected.shapiro_p)
    assert float(t["p"]) == pytest.approx(expected.p, rel=1e-5)
    assert float(t["effect"]) == pytest.approx(expected.effect, rel=1e-5) and t["effect_size"] == expected.effect_name
    assert "Shapiro" in t["conventions"]
    # Holm over every test the report made (a row without a test is not in the family)
    family = [float(r["p"]) if r["p"] else None for r in rows]
    adjusted = holm(family)
    assert [float(r["p_holm"]) if r["p_holm"] else None for r in rows] == [
        pytest.approx(a, rel=1e-4) if a is not None else None for a in adjusted
    ]
    rot = tests["Stage 2", "rotation_error_deg"]  # every pair equal: nothing to test
    assert (rot["pairs"], rot["pairs_differing"], rot["p"]) == ("6", "0", "")
    # SUS: P03 scored both 80, so five of the six pairs differ; N in r is all six pairs
    assert (tests["", "sus"]["pairs"], tests["", "sus"]["pairs_differing"]) == ("6", "5")

    for svg in tmp_path.glob("*.svg"):
        assert ET.parse(svg).getroot().tag.endswith("svg")
    for png in tmp_path.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    class Page(HTMLParser):
        def __init__(self):
            super().__init__()
            self.cells, self.images = [], []

        def handle_data(self, data):
            self.cells.append(data.strip())

        def handle_starttag(self, tag, attrs):
            if tag == "img":
                self.images.append(dict(attrs)["src"])

    page = Page()
    page.feed((tmp_path / "report.html").read_text())
    assert "17.21" in page.cells and "5.37" in page.cells  # the paper's Stage 1 times beside the study's
    assert all((tmp_path / src).exists() for src in page.images) and len(page.images) == 8
    # the paper's Table V beside the study's: mean voice of the five timed mrpos Stage 1 trials (P01's
    # repeat, which counts, recorded no command), 4.1 to 4.5 s
    assert "4.20" in page.cells and "4.30" in page.cells and "5.37" in page.cells

    # raw and weighted TLX in their own columns, each with its scheme; every item in its own row
    q = [r for r in read(tmp_path / "questionnaires.csv") if r["instrument"] == "nasa-tlx"]
    assert len(q) == 12 and {r["scheme"] for r in q} == {"NASA-TLX weighted (Hart & Staveland 1988)"}
    p1 = next(r for r in q if r["participant"] == "P01" and r["condition"] == "mrpos")
    # ratings 20, 25, 30, 20, 25, 30 weighted 5, 4, 3, 2, 1, 0: (100 + 100 + 90 + 40 + 25) / 15
    assert float(p1["nasa_tlx_weighted"]) == pytest.approx(355 / 15, abs=1e-4) and float(p1["nasa_tlx_raw"]) == 25.0
    items = read(tmp_path / "questionnaire_items.csv")
    assert len(items) == 12 * (6 + 15)  # the TLX sheets: six ratings, 15 choices (these SUS rows carry no items)
    assert {"item": "mental vs physical", "answer": "mental"}.items() <= items[-15].items()
    assert summary["", "manual", "nasa-tlx-raw"]["n"] == "6" and summary["", "manual", "nasa-tlx-weighted"]["n"] == "6"

    commands = read(tmp_path / "commands.csv")
    assert len(commands) == 6 and commands[0]["labels"] == "tissue box" and commands[0]["stt_s"] == "0.3"
    assert commands[0]["ahead_s"] == "0"  # understood after its voice: no draft
    breakdown = {r["participant"]: r for r in read(tmp_path / "time_breakdown.csv")}
    assert float(breakdown["P03"]["generation_s"]) == pytest.approx(4.2 + 0.3 + 0.8 + 0.01)
    assert breakdown["P03"]["voice_heard_s"] == "3.8" and breakdown["P03"]["commands"] == "1"
    summary_gen = {(r["stage"], r["condition"], r["metric"]): r for r in read(tmp_path / "summary.csv")}
    assert int(summary_gen["Stage 1", "manual", "generation_s"]["n"]) == 0  # manual placements are not timed


def test_what_a_draft_did_within_the_voice_is_not_counted_twice():
    """A command understood from its draft did its speech to text and extraction in the voice's
    closing silence, which voice_s already holds: the paper's measure counts that time once."""
    drafted = CommandTiming(2.6, None, 0.25, 0.15, 0.001, 0.02, 0.4)
    after = CommandTiming(2.6, None, 0.25, 0.15, 0.001, 0.42, 0.0)
    assert drafted.generation_s == pytest.approx(2.6 + 0.001)
    assert after.generation_s == pytest.approx(2.6 + 0.25 + 0.15 + 0.001)
    both = CommandBreakdown.of([HeardCommand("add", "created", None, timing=t) for t in (drafted, after)])
    assert both is not None and both.ahead_s == pytest.approx(0.4)
    assert both.generation_s == pytest.approx(drafted.generation_s + after.generation_s)
