"""Table definitions. Alembic migrations create them; a test checks the two never drift apart."""

from __future__ import annotations

from sqlalchemy import Boolean, Column, Index, Insert, Integer, LargeBinary, Table, Text, UniqueConstraint, false, text
from sqlalchemy.dialects.postgresql import insert as pg_insert
from sqlmodel import Field, SQLModel


class EventRow(SQLModel, table=True):
    """The append-only log. ``seq`` is the global order: commit order, since writers serialise."""

    __tablename__ = "events"
    __table_args__ = (
        UniqueConstraint("stream_id", "version", name="uq_events_stream_version"),
        Index("ix_events_type", "type"),
        Index("ix_events_actor_name", "actor_name"),
        # An event is taken back at most once; taking back the undo is a redo, a new event.
        Index("ux_events_undoes_seq", "undoes_seq", unique=True),
        {"sqlite_autoincrement": True},
    )

    seq: int | None = Field(default=None, sa_column=Column(Integer, primary_key=True, autoincrement=True))
    stream_id: str = Field(sa_column=Column(Text, nullable=False))
    stream_type: str = Field(sa_column=Column(Text, nullable=False))
    version: int = Field(sa_column=Column(Integer, nullable=False))
    type: str = Field(sa_column=Column(Text, nullable=False))
    schema_version: int = Field(sa_column=Column(Integer, nullable=False))
    payload: str = Field(sa_column=Column(Text, nullable=False))
    actor_name: str = Field(sa_column=Column(Text, nullable=False))
    actor_role: str = Field(sa_column=Column(Text, nullable=False))
    correlation_id: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    idempotency_key: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    undoes_seq: int | None = Field(default=None, sa_column=Column(Integer, nullable=True))
    recorded_at: str = Field(sa_column=Column(Text, nullable=False))


class LogRow(SQLModel, table=True):
    """Which event log this database holds: one row, made with the database. A new database starts
    a new log whose seqs begin again at 1, so a follower's cursor from another log means nothing
    here; a copy (``db copy``) is the same log and keeps the id."""

    __tablename__ = "log"

    id: str = Field(sa_column=Column(Text, primary_key=True))
    created_at: str = Field(sa_column=Column(Text, nullable=False))


class LabelRow(SQLModel, table=True):
    """Projection: each label's current state. Deleted labels stay, flagged, so they can be restored."""

    __tablename__ = "labels"
    __table_args__ = (
        Index(
            "ux_labels_live_name_key",
            "name_key",
            unique=True,
            sqlite_where=text("deleted = 0"),
            postgresql_where=text("NOT deleted"),
        ),
    )

    id: str = Field(sa_column=Column(Text, primary_key=True))
    name: str = Field(sa_column=Column(Text, nullable=False))
    name_key: str = Field(sa_column=Column(Text, nullable=False))
    aliases: str = Field(sa_column=Column(Text, nullable=False))
    x: float
    y: float
    z: float
    version: int
    deleted: bool
    created_by: str = Field(sa_column=Column(Text, nullable=False))
    created_seq: int
    updated_seq: int
    created_at: str = Field(sa_column=Column(Text, nullable=False))
    updated_at: str = Field(sa_column=Column(Text, nullable=False))


class BeaconRow(SQLModel, table=True):
    """Projection: each beacon's current pose in the image-target frame."""

    __tablename__ = "beacons"

    id: str = Field(sa_column=Column(Text, primary_key=True))
    x: float
    y: float
    z: float
    qx: float
    qy: float
    qz: float
    qw: float
    label_id: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    version: int
    deleted: bool
    created_by: str = Field(sa_column=Column(Text, nullable=False))
    created_seq: int
    updated_seq: int
    created_at: str = Field(sa_column=Column(Text, nullable=False))
    updated_at: str = Field(sa_column=Column(Text, nullable=False))


class NavigationRow(SQLModel, table=True):
    """Projection: each navigation request's latest status (goal pose in the image-target frame)."""

    __tablename__ = "navigations"
    __table_args__ = (Index("ix_navigations_status", "status"),)

    id: str = Field(sa_column=Column(Text, primary_key=True))
    beacon_id: str = Field(sa_column=Column(Text, nullable=False))
    robot_id: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    x: float
    y: float
    z: float
    qx: float
    qy: float
    qz: float
    qw: float
    status: str = Field(sa_column=Column(Text, nullable=False))
    cancel_requested: bool
    feedback: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    error_code: int | None = Field(default=None, sa_column=Column(Integer, nullable=True))
    error_msg: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    # a route's stops, JSON [{beacon_id, position, rotation}, ...]; NULL for a Go to one beacon
    waypoints: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    chosen: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    version: int
    deleted: bool
    created_by: str = Field(sa_column=Column(Text, nullable=False))
    created_seq: int
    updated_seq: int
    created_at: str = Field(sa_column=Column(Text, nullable=False))
    updated_at: str = Field(sa_column=Column(Text, nullable=False))


class StudyRow(SQLModel, table=True):
    """Projection: each study as it stands — its definition, participants and answer sheets as
    JSON (``body``; read whole, never queried inside)."""

    __tablename__ = "studies"

    id: str = Field(sa_column=Column(Text, primary_key=True))
    name: str = Field(sa_column=Column(Text, nullable=False))
    body: str = Field(sa_column=Column(Text, nullable=False))
    version: int
    deleted: bool
    created_by: str = Field(sa_column=Column(Text, nullable=False))
    created_seq: int
    updated_seq: int
    created_at: str = Field(sa_column=Column(Text, nullable=False))
    updated_at: str = Field(sa_column=Column(Text, nullable=False))


class TrialRow(SQLModel, table=True):
    """Projection: each trial, whether it still runs (``ended_seq`` NULL) and the commands heard in it."""

    __tablename__ = "trials"
    __table_args__ = (Index("ix_trials_study_id", "study_id"), Index("ix_trials_token_name", "token_name"))

    id: str = Field(sa_column=Column(Text, primary_key=True))
    study_id: str = Field(sa_column=Column(Text, nullable=False))
    participant: str = Field(sa_column=Column(Text, nullable=False))
    condition: str = Field(sa_column=Column(Text, nullable=False))
    stage: str = Field(sa_column=Column(Text, nullable=False))
    token_name: str = Field(sa_column=Column(Text, nullable=False))
    participant_ends: bool
    practice: bool = Field(default=False, sa_column=Column(Boolean, nullable=False, server_default=false()))
    cleared: str = Field(default="[]", sa_column=Column(Text, nullable=False, server_default="[]"))  # JSON ids
    ended_seq: int | None = Field(default=None, sa_column=Column(Integer, nullable=True))
    ended_at: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    commands: str = Field(sa_column=Column(Text, nullable=False))
    version: int
    deleted: bool
    created_by: str = Field(sa_column=Column(Text, nullable=False))
    created_seq: int
    updated_seq: int
    created_at: str = Field(sa_column=Column(Text, nullable=False))
    updated_at: str = Field(sa_column=Column(Text, nullable=False))


class TokenRow(SQLModel, table=True):
    """API tokens. Only a SHA-256 of each token is kept: tokens are random, so no slow hash is needed."""

    __tablename__ = "tokens"
    __table_args__ = (UniqueConstraint("token_hash", name="uq_tokens_token_hash"),)

    name: str = Field(sa_column=Column(Text, primary_key=True))
    role: str = Field(sa_column=Column(Text, nullable=False))
    token_hash: str = Field(sa_column=Column(Text, nullable=False))
    created_at: str = Field(sa_column=Column(Text, nullable=False))
    revoked_at: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    robot_id: str | None = Field(default=None, sa_column=Column(Text, nullable=True))  # a daemon bound to one robot


class IdempotencyRow(SQLModel, table=True):
    """One row per idempotency key and actor: which events it recorded and the answer it got."""

    __tablename__ = "idempotency_keys"

    actor_name: str = Field(sa_column=Column(Text, primary_key=True))
    key: str = Field(sa_column=Column(Text, primary_key=True))
    fingerprint: str = Field(sa_column=Column(Text, nullable=False))
    first_seq: int | None = Field(default=None, sa_column=Column(Integer, nullable=True))
    last_seq: int | None = Field(default=None, sa_column=Column(Integer, nullable=True))
    status_code: int
    response_body: str = Field(sa_column=Column(Text, nullable=False))
    etag: str | None = Field(default=None, sa_column=Column(Text, nullable=True))
    recorded_at: str = Field(sa_column=Column(Text, nullable=False))


class ParticipantKeyRow(SQLModel, table=True):
    """The key each study participant's personal fields are sealed with, outside the event log:
    destroying it (a withdrawal) makes them unreadable in the log, its copies and its replicas."""

    __tablename__ = "participant_keys"

    study_id: str = Field(sa_column=Column(Text, primary_key=True))
    participant: str = Field(sa_column=Column(Text, primary_key=True))
    key: bytes = Field(sa_column=Column(LargeBinary, nullable=False))
    created_at: str = Field(sa_column=Column(Text, nullable=False))


class RobotPoseRow(SQLModel, table=True):
    """Each robot's latest pose (image-target frame) and when it came (Unix time): shared by replicas."""

    __tablename__ = "robot_poses"

    robot_id: str = Field(sa_column=Column(Text, primary_key=True))
    x: float
    y: float
    z: float
    qx: float
    qy: float
    qz: float
    qw: float
    reported_at: float


class RobotMapRow(SQLModel, table=True):
    """Each robot's latest map: its fields as JSON (``meta``) apart from its cells (``data``), so that
    a robot list reads the one without the other. Shared by replicas."""

    __tablename__ = "robot_maps"

    robot_id: str = Field(sa_column=Column(Text, primary_key=True))
    digest: str = Field(sa_column=Column(Text, nullable=False))
    meta: str = Field(sa_column=Column(Text, nullable=False))
    data: str = Field(sa_column=Column(Text, nullable=False))
    reported_at: float


class RobotPathRow(SQLModel, table=True):
    """Each robot's latest planned path (domain.robots.RobotPath as JSON): shared by replicas."""

    __tablename__ = "robot_paths"

    robot_id: str = Field(sa_column=Column(Text, primary_key=True))
    body: str = Field(sa_column=Column(Text, nullable=False))
    reported_at: float


class RobotConditionRow(SQLModel, table=True):
    """Each robot's latest condition (domain.robots.RobotCondition as JSON): shared by replicas."""

    __tablename__ = "robot_conditions"

    robot_id: str = Field(sa_column=Column(Text, primary_key=True))
    body: str = Field(sa_column=Column(Text, nullable=False))
    reported_at: float


def replace_row(table: Table, dialect: str) -> Insert:
    """An insert that replaces the row with the same primary key, in ``dialect``'s words."""
    if dialect != "postgresql":
        return table.insert().prefix_with("OR REPLACE")
    statement = pg_insert(table)
    key = list(table.primary_key.columns)
    changes = {c.name: statement.excluded[c.name] for c in table.c if c not in key}
    return statement.on_conflict_do_update(index_elements=key, set_=changes)


metadata = SQLModel.metadata
# SQLModel's table classes carry their Table; its type stubs do not say so.
events: Table = EventRow.__table__  # type: ignore[attr-defined]
log: Table = LogRow.__table__  # type: ignore[attr-defined]
labels: Table = LabelRow.__table__  # type: ignore[attr-defined]
beacons: Table = BeaconRow.__table__  # type: ignore[attr-defined]
navigations: Table = NavigationRow.__table__  # type: ignore[attr-defined]
tokens: Table = TokenRow.__table__  # type: ignore[attr-defined]
idempotency_keys: Table = IdempotencyRow.__table__  # type: ignore[attr-defined]
robot_poses: Table = RobotPoseRow.__table__  # type: ignore[attr-defined]
robot_maps: Table = RobotMapRow.__table__  # type: ignore[attr-defined]
robot_paths: Table = RobotPathRow.__table__  # type: ignore[attr-defined]
robot_conditions: Table = RobotConditionRow.__table__  # type: ignore[attr-defined]
studies: Table = StudyRow.__table__  # type: ignore[attr-defined]
trials: Table = TrialRow.__table__  # type: ignore[attr-defined]
participant_keys: Table = ParticipantKeyRow.__table__  # type: ignore[attr-defined]
