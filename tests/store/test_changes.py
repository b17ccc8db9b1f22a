"""The commit counter that lets hot reads skip the database: it must never hide a commit."""

from __future__ import annotations

import sqlite3
import uuid

import pytest

from mrpos.backend.domain.events import Actor
from mrpos.backend.domain.geometry import Vec3
from mrpos.backend.services import labels
from mrpos.backend.store.changes import ChangeCounter, Memo
from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.event_store import EventStore
from mrpos.backend.store.tokens import TokenRepository

ADA = Actor("ada", "admin")


def _add_label(store: EventStore, name: str) -> None:
    with store.write(ADA) as tx:
        labels.create(tx, str(uuid.uuid4()), name, [], Vec3(1.0, 0.0, 2.0))


@pytest.fixture
def counter(db_path):
    c = ChangeCounter(db_path)
    yield c
    c.close()


@pytest.fixture
def writer(db_path):
    """This process's own writer, as the server's routes use it."""
    w = EventStore(db_path)
    yield w
    w.dispose()


def test_the_counter_moves_on_every_commit_by_anyone_and_only_then(db_path, counter, writer):
    first = counter.now()
    with sqlite3.connect(db_path) as other:  # reads do not count
        other.execute("SELECT count(*) FROM events").fetchone()
    assert counter.now() == first
    _add_label(writer, "chair")
    second = counter.now()
    assert second != first
    cli = TokenRepository(make_engine(db_path))  # another program on the same file: `mrpos token`
    cli.create("wall-display", "viewer")
    cli.engine.dispose()
    assert counter.now() != second


def test_a_memo_forgets_at_the_next_commit(counter, writer):
    memo = Memo(counter)
    memo.put(memo.mark(), "state", "before")
    assert memo.get(memo.mark(), "state") == "before"
    _add_label(writer, "chair")
    assert memo.get(memo.mark(), "state") is None


def test_an_answer_computed_before_a_commit_is_not_filed_after_it(counter, writer):
    memo = Memo(counter)
    slow = memo.mark()  # a reader starts computing...
    _add_label(writer, "chair")  # ...a commit lands...
    memo.put(memo.mark(), "state", "after")  # ...a later reader files its answer first
    memo.put(slow, "state", "before")  # the slow one's answer must not replace it
    assert memo.get(memo.mark(), "state") == "after"


def test_without_a_counter_nothing_is_remembered():
    memo = Memo(None)  # PostgreSQL: every read asks the database
    memo.put(memo.mark(), "state", "x")
    assert memo.get(memo.mark(), "state") is None


def test_the_room_read_sees_a_write_made_by_another_program_at_once(client, db_path):
    before = client.get("/v1/state")
    assert client.get("/v1/state").headers["ETag"] == before.headers["ETag"]  # served from memory
    other = EventStore(db_path)  # e.g. a second server on the same file
    try:
        _add_label(other, "sofa")
    finally:
        other.dispose()
    after = client.get("/v1/state", headers={"If-None-Match": before.headers["ETag"]})
    assert after.status_code == 200 and after.headers["ETag"] != before.headers["ETag"]
    assert [label["name"] for label in after.json()["labels"]] == ["sofa"]
    assert [b["id"] for b in client.get("/v1/beacons").json()] == []
