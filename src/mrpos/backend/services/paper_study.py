"""The paper's experiment as a preset (backend/data/paper-study.json): its two stages written as
the places their targets face, resolved against a room's labels, and the paper's own means for
a report to show beside a study's."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

from ..domain import payloads as P
from ..domain.errors import NotFound
from ..domain.state import LabelState, name_key
from ..domain.study import standing_facing

PRESET = Path(__file__).resolve().parent.parent / "data" / "paper-study.json"  # package data


@cache
def _preset() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(PRESET.read_text())
    return data


def name() -> str:
    return str(_preset()["name"])


def conditions() -> list[str]:
    return list(_preset()["conditions"])


def consent_template() -> P.ConsentText:
    """The kit's consent text, for a study that brings none: marked as a template to replace."""
    c = _preset()["consent"]
    return P.ConsentText(str(c["version"]), str(c["text"]))


def instructions() -> list[P.Instruction]:
    """The kit's instructions per condition, for a study that brings none."""
    return [P.Instruction(str(i["condition"]), str(i["text"]), None) for i in _preset()["instructions"]]


def tlx() -> str:
    return str(_preset()["tlx"])


def figures() -> dict[str, Any]:
    """The paper's means per stage and its questionnaire results, keyed as the report's metrics."""
    paper: dict[str, Any] = _preset()["paper"]
    return paper


def stages(labels: list[LabelState]) -> list[P.StudyStage]:
    """The preset's stages in a room: each target where its place is faced at its heading."""
    by_name = {name_key(label.name): label for label in labels}
    out = []
    for stage in _preset()["stages"]:
        targets = []
        for t in stage["targets"]:
            label = by_name.get(name_key(t["label"]))
            if label is None:
                raise NotFound(f"the paper's {stage['name']} faces the {t['label']}, which this room has no label for")
            spot = standing_facing(label.position, t["yaw_deg"], t["distance_m"])
            targets.append(P.StageTarget(spot, float(t["yaw_deg"]), label.id))
        out.append(P.StudyStage(stage["name"], tuple(targets)))
    return out
