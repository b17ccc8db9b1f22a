"""/v1/me: who the caller's token is (a page offers an experimenter's controls to an admin only)."""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel

from ..deps import Reader

router = APIRouter(tags=["auth"])


class Me(BaseModel):
    name: str
    role: str
    robot_id: str | None


@router.get("/v1/me", response_model=Me)
def me(actor: Reader) -> Me:
    return Me(name=actor.name, role=actor.role, robot_id=actor.robot)
