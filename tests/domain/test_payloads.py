"""One typed payload per event type: what is recorded, read back, undone and documented."""

from dataclasses import fields

import pytest

from mrpos.backend.domain import payloads as P
from mrpos.backend.domain.events import EventType, StreamType
from mrpos.backend.domain.geometry import Quat, Vec3

HERE, THERE = Vec3(1.0, 0.0, 2.0), Vec3(-0.5, 0.0, 3.0)
TURN = Quat(0.0, 0.6, 0.0, 0.8)


def test_every_event_type_has_a_payload_class_and_an_example_that_round_trips():
    examples = {
        P.LabelCreated: P.LabelCreated("chair", HERE, ("seat",)),
        P.LabelRenamed: P.LabelRenamed("stool", "chair"),
        P.LabelAliasesChanged: P.LabelAliasesChanged(("seat",), ()),
        P.LabelMoved: P.LabelMoved(THERE, HERE),
        P.Nothing: P.Nothing(),
        P.BeaconCreated: P.BeaconCreated(HERE, TURN, "l1"),
        P.BeaconMoved: P.BeaconMoved(THERE, TURN, None, HERE, Quat(0, 0, 0, 1), "l1"),
        P.NavigationRequested: P.NavigationRequested("b1", HERE, TURN, None),
        P.NavigationReport: P.NavigationReport(robot_id="r1", distance_remaining_m=1.5),
        P.StudyCreated: P.StudyCreated(
            "pilot",
            ("mrpos", "manual"),
            (P.StudyStage("Stage 1", (P.StageTarget(HERE, 210.0, "l1"),)),),
            consent=(P.ConsentText("v1", "I agree."),),
            instructions=(P.Instruction("mrpos", "Speak and point.", "Stage 1"),),
            tlx="weighted",
        ),
        P.ParticipantRegistered: P.ParticipantRegistered("P01", ("manual", "mrpos")),
        P.ParticipantWithdrawn: P.ParticipantWithdrawn("P01"),
        P.QuestionnaireAnswered: P.QuestionnaireAnswered("P01", "mrpos", "sus", (3,) * 10, 50.0),
        P.TrialStarted: P.TrialStarted("s1", "P01", "mrpos", "Stage 1", "hl2", practice=True, cleared=("b1",)),
        P.TrialEnded: P.TrialEnded(restored=("b1",), removed=("b2",)),
        P.ConsentRecorded: P.ConsentRecorded("P01", "v1"),
        P.PromptSent: P.PromptSent("hl2", "P01", "sus", "mrpos"),
        P.PromptDone: P.PromptDone("hl2", 41),
        P.CommandHeard: P.CommandHeard("add", "ignored", "the chair is broken", "not a request", ()),
    }
    assert set(EventType) == set(P.PAYLOAD_TYPES)
    for etype, cls in P.PAYLOAD_TYPES.items():
        example = examples[cls]
        assert P.decode(etype, P.encode(example)) == example


def test_the_recorded_json_is_the_wire_format_clients_read():
    assert P.encode(P.BeaconCreated(HERE, TURN, None)) == {
        "position": {"x": 1.0, "y": 0.0, "z": 2.0},
        "rotation": {"x": 0.0, "y": 0.6, "z": 0.0, "w": 0.8},
        "label_id": None,
    }
    assert P.encode(P.LabelCreated("chair", HERE)) == {"name": "chair", "position": HERE.as_dict(), "aliases": []}
    # a report records only what the robot said; a request keeps its explicit "any robot"
    assert P.encode(P.NavigationReport(error_code=3, error_msg="blocked")) == {"error_code": 3, "error_msg": "blocked"}
    assert P.encode(P.NavigationRequested("b1", HERE, TURN))["robot_id"] is None
    assert P.encode(P.Nothing()) == {}
    # a trial ended before the room could be given back, and a study from before consent, read as they were
    assert P.decode(EventType.TRIAL_ENDED, {}) == P.TrialEnded()
    assert P.decode(EventType.STUDY_CREATED, {"name": "s", "conditions": ["manual"], "stages": []}).consent == ()


def test_a_payload_of_the_wrong_type_or_shape_is_refused():
    with pytest.raises(TypeError, match="carries a BeaconCreated"):
        P.new_event("b1", StreamType.BEACON, 1, EventType.BEACON_CREATED, P.Nothing())
    with pytest.raises(ValueError):
        P.decode(EventType.LABEL_RENAMED, {"name": "stool"})  # no previous_name: undo could not work


def test_a_change_reversed_swaps_every_value_with_its_previous_one():
    moved = P.BeaconMoved(THERE, TURN, None, HERE, Quat(0, 0, 0, 1), "l1")
    assert P.reversed_change(moved) == P.BeaconMoved(HERE, Quat(0, 0, 0, 1), "l1", THERE, TURN, None)
    assert P.reversed_change(P.reversed_change(moved)) == moved
    for cls in set(P.PAYLOAD_TYPES.values()):
        swaps = getattr(cls, "SWAPS", ())
        names = {f.name for f in fields(cls)}
        assert all(now in names and before in names for now, before in swaps), cls
    assert P.reversed_change(P.Nothing()) is None


def test_the_openapi_document_publishes_each_payload(client):
    doc = client.get("/openapi.json").json()
    schemas = doc["components"]["schemas"]
    # every field but those added later, which an event leaves out where unset (placed_in_s)
    optional = set(P.BeaconMoved.OMIT_IF_NONE)
    assert schemas["BeaconMovedPayload"]["required"] == [
        f.name for f in fields(P.BeaconMoved) if f.name not in optional
    ]
    assert {"Vec3", "Quat"} <= set(schemas)
    refs = {r["$ref"].rsplit("/", 1)[1] for r in schemas["Event"]["properties"]["payload"]["anyOf"]}
    assert refs == {f"{cls.__name__}Payload" for cls in P.PAYLOAD_TYPES.values()}
