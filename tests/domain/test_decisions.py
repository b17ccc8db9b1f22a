"""The domain decides events from state alone; these tests need no database."""

import itertools
import re

import pytest

from mrpos.backend.domain import decisions
from mrpos.backend.domain.errors import Conflict, InvalidInput
from mrpos.backend.domain.events import Actor, EventMeta, EventType, RecordedEvent, StreamType
from mrpos.backend.domain.geometry import Quat, Vec3, facing
from mrpos.backend.domain.state import World, apply

META = EventMeta(Actor("t", "headset"), "2026-01-01T00:00:00Z")


_SEQ = itertools.count(1)


def record(world: World, new):
    """Pretend to record ``new`` and fold it into ``world``."""
    out = []
    for ev in new if isinstance(new, list) else [new]:
        rec = RecordedEvent(
            next(_SEQ),
            ev.stream_id,
            ev.stream_type,
            ev.version,
            ev.type,
            ev.schema_version,
            ev.payload,
            EventMeta(META.actor, META.recorded_at, undoes_seq=ev.undoes_seq),
        )
        world.apply(rec)
        out.append(rec)
    return out


def test_label_names_are_trimmed_bounded_and_unique_case_insensitively():
    w = World.empty()
    record(w, decisions.create_label("a", "  Coffee   machine ", ["espresso"], Vec3(1, 0, 1), []))
    assert w.labels["a"].name == "Coffee machine"
    with pytest.raises(Conflict):
        decisions.create_label("b", "coffee MACHINE", [], Vec3(0, 0, 0), list(w.labels.values()))
    with pytest.raises(Conflict):  # an alias of another label is taken too: speech must pick one label
        decisions.create_label("b", "Espresso", [], Vec3(0, 0, 0), list(w.labels.values()))
    for bad in ["", "   ", "x" * 65]:
        with pytest.raises(InvalidInput):
            decisions.create_label("c", bad, [], Vec3(0, 0, 0), [])
    assert decisions.create_label("c", "x" * 64, [], Vec3(0, 0, 0), []).payload["name"] == "x" * 64


@pytest.mark.parametrize(
    ("name", "said"),
    [
        ("do\u200bor2", "U+200B (ZERO WIDTH SPACE) at position 3"),
        ("door\u00ad2", "U+00AD (SOFT HYPHEN)"),
        ("do\u200dor2", "U+200D (ZERO WIDTH JOINER)"),
        ("do\u034for2", "U+034F (COMBINING GRAPHEME JOINER)"),
        ("door\U000e0041", "U+E0041 (TAG LATIN CAPITAL LETTER A)"),
        ("door\ufe0f", "U+FE0F"),
        ("d\u043e\u043er2", "mixes scripts in the word 'd\u043e\u043er2' (CYRILLIC, LATIN)"),  # Cyrillic o's
        ("\u0441hair", "mixes scripts"),  # a Cyrillic es for the c
    ],
)
def test_look_alike_names_are_refused_naming_the_character(name, said):
    with pytest.raises(InvalidInput, match=re.escape(said)):
        decisions.create_label("x", name, [], Vec3(0, 0, 0), [])
    with pytest.raises(InvalidInput, match=re.escape(said.replace("name", "alias"))):
        decisions.create_label("x", "door", [name], Vec3(0, 0, 0), [])


@pytest.mark.parametrize("name", ["дверь", "TV тумба", "café", "Straße", "コーヒーメーカー", "chair 2", "ＴＶ"])
def test_names_in_one_script_per_word_are_taken(name):
    assert decisions.create_label("x", name, [], Vec3(0, 0, 0), []).payload["name"] == name


def test_aliases_are_deduplicated_and_exclude_the_own_name():
    ev = decisions.create_label("a", "Television", ["TV", "tv", "television", "telly"], Vec3(0, 0, 0), [])
    assert ev.payload["aliases"] == ["TV", "telly"]


def test_unchanged_patch_records_nothing_and_each_change_is_its_own_event():
    w = World.empty()
    record(w, decisions.create_label("a", "Chair", [], Vec3(1, 0, 1), []))
    s = w.labels["a"]
    assert decisions.change_label(s, [s], name="Chair", position=Vec3(1, 0, 1)) == []
    evs = decisions.change_label(s, [s], name="Armchair", position=Vec3(2, 0, 2))
    assert [e.type for e in evs] == [EventType.LABEL_RENAMED, EventType.LABEL_MOVED]
    assert [e.version for e in evs] == [2, 3]
    assert evs[0].payload == {"name": "Armchair", "previous_name": "Chair"}


def test_beacon_without_rotation_faces_its_label_and_keeps_facing_it_when_moved():
    w = World.empty()
    record(w, decisions.create_label("tv", "TV", [], Vec3(-0.5, 1.0, -1.5), []))
    tv = w.labels["tv"]
    created = decisions.create_beacon("b", Vec3(0, 0, 0), None, tv)
    assert Quat.from_dict(created.payload["rotation"]) == facing(Vec3(0, 0, 0), tv.position)
    record(w, created)
    [moved] = decisions.move_beacon(w.beacons["b"], position=Vec3(1, 0, 1), current_label=tv)
    assert Quat.from_dict(moved.payload["rotation"]) == facing(Vec3(1, 0, 1), tv.position)
    assert moved.payload["previous_position"] == {"x": 0, "y": 0, "z": 0}


def test_explicit_rotation_wins_and_is_normalised():
    ev = decisions.create_beacon("b", Vec3(0, 0, 0), Quat(0, 0, 0, 2), None)
    assert ev.payload["rotation"] == {"x": 0, "y": 0, "z": 0, "w": 1}
    with pytest.raises(InvalidInput):
        decisions.create_beacon("b", Vec3(0, 0, 0), None, None)


def test_compensation_inverts_each_kind_of_event_and_undo_of_undo_is_redo():
    w = World.empty()
    [c] = record(w, decisions.create_label("a", "Chair", [], Vec3(1, 0, 1), []))
    [r] = record(w, decisions.change_label(w.labels["a"], [], name="Stool"))
    [u] = record(w, decisions.compensate(r, w.labels["a"], []))
    assert u.type is EventType.LABEL_RENAMED and w.labels["a"].name == "Chair" and u.meta.undoes_seq == r.seq
    [redo] = record(w, decisions.compensate(u, w.labels["a"], []))
    assert w.labels["a"].name == "Stool" and redo.meta.undoes_seq == u.seq
    [d] = record(w, decisions.compensate(c, w.labels["a"], []))
    assert d.type is EventType.LABEL_DELETED and w.labels["a"].deleted
    [back] = record(w, decisions.compensate(d, w.labels["a"], []))
    assert back.type is EventType.LABEL_RESTORED and not w.labels["a"].deleted


def test_restoring_a_label_whose_name_was_taken_meanwhile_is_a_conflict():
    w = World.empty()
    record(w, decisions.create_label("a", "Chair", [], Vec3(1, 0, 1), []))
    [d] = record(w, decisions.delete_label(w.labels["a"]))
    record(w, decisions.create_label("b", "chair", [], Vec3(2, 0, 2), list(w.labels.values())))
    with pytest.raises(Conflict):
        decisions.compensate(d, w.labels["a"], list(w.labels.values()))


def test_apply_refuses_events_before_creation():
    ev = RecordedEvent(1, "x", StreamType.BEACON, 1, EventType.BEACON_MOVED, 1, {}, META)
    with pytest.raises(ValueError):
        apply(None, ev)
