"""API tokens: random secrets handed out once; only their SHA-256 is stored."""

from __future__ import annotations

import hashlib
import re
import secrets
from dataclasses import dataclass
from typing import cast

from sqlalchemy import Connection, Engine, select, update
from sqlalchemy.exc import IntegrityError

from ..domain.errors import Conflict, InvalidInput, NotFound
from ..domain.events import Actor, Role
from .changes import ChangeCounter, Memo
from .event_store import utc_now
from .schema import tokens

TOKEN_PREFIX = "mrpos_"
ROBOT_ID = re.compile(r"[A-Za-z0-9._-]{1,64}")


@dataclass(frozen=True)
class TokenInfo:
    name: str
    role: Role
    created_at: str
    revoked_at: str | None
    robot_id: str | None = None


def _hash(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


def live_role(conn: Connection, name: str) -> Role | None:
    """The role of the live (unrevoked) token named ``name``, read in the caller's transaction."""
    r = conn.execute(select(tokens.c.role).where(tokens.c.name == name, tokens.c.revoked_at.is_(None))).first()
    return Role(r.role) if r else None


class TokenRepository:
    def __init__(self, engine: Engine, changes: ChangeCounter | None = None):
        """``changes``: the database's commit counter, if it has one; then a token's answer is
        remembered until the next commit (a revocation is one) instead of queried per request."""
        self.engine = engine
        self._answers = Memo(changes)

    def create(self, name: str, role: Role | str, *, replace: bool = False, robot_id: str | None = None) -> str:
        """A new token for ``name``; with ``replace``, an existing token of that name stops working.
        ``robot_id``: a daemon token that may speak for that robot only."""
        name = name.strip()
        if not 1 <= len(name) <= 64:
            raise InvalidInput("token name must be 1 to 64 characters")
        try:
            role = Role(role)
        except ValueError:
            raise InvalidInput(f"role must be one of {', '.join(r.value for r in Role)}") from None
        if robot_id is not None and (role is not Role.DAEMON or not ROBOT_ID.fullmatch(robot_id)):
            raise InvalidInput(
                "--robot binds a daemon token to one robot: role daemon, and an id of 1 to 64 letters, "
                "digits, '.', '_' or '-'"
            )
        token = TOKEN_PREFIX + secrets.token_urlsafe(32)
        row = {
            "name": name,
            "role": role.value,
            "token_hash": _hash(token),
            "created_at": utc_now(),
            "revoked_at": None,
            "robot_id": robot_id,
        }
        with self.engine.connect() as conn, conn.execution_options(mrpos_begin="IMMEDIATE").begin():
            if replace:
                conn.execute(tokens.delete().where(tokens.c.name == name))
            try:
                conn.execute(tokens.insert().values(row))
            except IntegrityError:
                raise Conflict(f"a token named '{name}' exists; revoke it first or pick another name") from None
        return token

    def list(self) -> list[TokenInfo]:
        with self.engine.connect() as conn:
            rows = conn.execute(select(tokens).order_by(tokens.c.created_at)).all()
        return [TokenInfo(r.name, Role(r.role), r.created_at, r.revoked_at, r.robot_id) for r in rows]

    def revoke(self, name: str) -> None:
        with self.engine.connect() as conn, conn.execution_options(mrpos_begin="IMMEDIATE").begin():
            done = conn.execute(
                update(tokens).where(tokens.c.name == name, tokens.c.revoked_at.is_(None)).values(revoked_at=utc_now())
            )
            if done.rowcount == 0:
                raise NotFound(f"no live token named '{name}'")

    def authenticate(self, token: str) -> Actor | None:
        """The actor a token stands for, or None if it is unknown or revoked (as of the last commit)."""
        digest = _hash(token)
        mark = self._answers.mark()
        known = self._answers.get(mark, digest)
        if known is not None:
            return cast(tuple[Actor | None], known)[0]
        with self.engine.connect() as conn:
            r = conn.execute(
                select(tokens.c.name, tokens.c.role, tokens.c.robot_id).where(
                    tokens.c.token_hash == digest, tokens.c.revoked_at.is_(None)
                )
            ).first()
        actor = Actor(r.name, r.role, r.robot_id) if r else None
        self._answers.put(mark, digest, (actor,))
        return actor
