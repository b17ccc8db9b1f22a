"""The daemon's HTTP side: the event stream it follows and the reports it sends, read and written
through the backend's wire shapes (mrpos.backend.wire), so that a field the two disagree on fails
here, by name, not as a KeyError deep in the daemon."""

from __future__ import annotations

import logging
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import httpx
from httpx_sse import connect_sse
from pydantic import TypeAdapter

from mrpos.backend import wire

log = logging.getLogger("mrpos.daemon")
_NAVIGATIONS = TypeAdapter(list[wire.Navigation])
_ROBOTS = TypeAdapter(list[wire.Robot])


class LogStartedOver(Exception):
    """The backend now holds another event log (a database made anew): a cursor into the old one
    names nothing there, and following it would skip every event up to that seq."""

    def __init__(self, log_id: str, head: int):
        super().__init__(f"the backend holds another event log now ({log_id}, {head} events)")
        self.log_id, self.head = log_id, head


class BackendClient:
    """``transport`` is the test seam: any httpx transport (e.g. httpx.MockTransport) may stand in."""

    def __init__(self, base_url: str, token: str, transport: httpx.BaseTransport | None = None, ca_file: str = ""):
        self._http = httpx.Client(
            base_url=base_url,
            headers={"Authorization": f"Bearer {token}"},
            timeout=10.0,
            transport=transport,
            verify=ca_file or True,
        )
        self._stream: httpx.Response | None = None  # the event stream being read
        self.last_heard: float | None = None  # time.time() of the stream's last message, pings included

    def close(self) -> None:
        self._http.close()

    def interrupt(self) -> None:
        """Unblock the event stream's read (from another thread); reports can still be sent."""
        stream = self._stream
        if stream is not None:
            stream.close()

    def state(self) -> wire.State:
        r = self._http.get("/v1/state")
        r.raise_for_status()
        return wire.State.model_validate_json(r.content)

    def navigation(self, navigation_id: str) -> wire.Navigation:
        r = self._http.get(f"/v1/navigations/{navigation_id}")
        r.raise_for_status()
        return wire.Navigation.model_validate_json(r.content)

    def navigations(self, statuses: list[str]) -> list[wire.Navigation]:
        """The newest navigations (up to 500) in these statuses, from GET /v1/navigations."""
        r = self._http.get("/v1/navigations", params={"status": statuses, "limit": 500})
        r.raise_for_status()
        return _NAVIGATIONS.validate_json(r.content)

    def report(self, navigation_id: str, status: str, attempts: int = 4, **details: Any) -> None:
        """A report lost to a busy or restarting backend would leave the navigation stuck, so transient
        failures are retried under one Idempotency-Key: a retry of a write that did land is answered
        from the record instead of being recorded twice."""
        report = wire.NavigationReport.model_validate({"status": status, **details})
        body = report.model_dump(mode="json", exclude_none=True)
        headers = {"Idempotency-Key": f"report-{uuid.uuid4()}"}
        for attempt in range(attempts):
            try:
                r = self._http.post(f"/v1/navigations/{navigation_id}/report", json=body, headers=headers)
            except httpx.TransportError:
                if attempt == attempts - 1:
                    raise
            else:
                if r.status_code == 409:
                    log.info("report %s for %s refused: %s", status, navigation_id, r.json().get("detail"))
                    return
                if r.status_code < 500 or attempt == attempts - 1:
                    r.raise_for_status()
                    return
            time.sleep(0.25 * 2**attempt)

    def robot_pose(
        self, robot_id: str, position: tuple[float, float, float], rotation: tuple[float, float, float, float]
    ) -> None:
        x, y, z = position
        qx, qy, qz, qw = rotation
        pose = wire.RobotPoseIn(position=wire.Vector3(x=x, y=y, z=z), rotation=wire.Quaternion(x=qx, y=qy, z=qz, w=qw))
        self._http.post(f"/v1/robots/{robot_id}/pose", json=pose.model_dump(mode="json")).raise_for_status()

    def robot_condition(self, robot_id: str, body: dict[str, Any]) -> None:
        condition = wire.RobotConditionIn.model_validate(body)
        self._http.put(f"/v1/robots/{robot_id}/condition", json=condition.model_dump(mode="json")).raise_for_status()

    def robot_map(self, robot_id: str, body: dict[str, Any]) -> str:
        """PUT the robot's map; the backend's digest of it comes back."""
        grid = wire.RobotMapIn.model_validate(body).model_dump(mode="json")
        r = self._http.put(f"/v1/robots/{robot_id}/map", json=grid, timeout=60.0)
        r.raise_for_status()
        return wire.RobotMapInfo.model_validate_json(r.content).digest

    def held_map_digest(self, robot_id: str) -> str | None:
        """The digest of the map the backend holds for this robot (None: none), from GET /v1/robots."""
        r = self._http.get("/v1/robots")
        r.raise_for_status()
        mine = next((x for x in _ROBOTS.validate_json(r.content) if x.robot_id == robot_id), None)
        return mine.map.digest if mine and mine.map else None

    def robot_path(self, robot_id: str, frame_id: str, points: Sequence[tuple[float, float]]) -> None:
        path = wire.RobotPathIn(frame_id=frame_id, poses=[wire.PathPoint(x=x, y=y) for x, y in points])
        self._http.put(f"/v1/robots/{robot_id}/path", json=path.model_dump(mode="json")).raise_for_status()

    def events(
        self, after: int, stop: Callable[[], bool], max_backoff_s: float = 10.0, log_id: str | None = None
    ) -> Iterator[wire.Event]:
        """Every event after ``after`` of log ``log_id``, forever: reconnects with backoff when the
        backend goes away, and raises LogStartedOver when it comes back with another log."""
        backoff = 0.5
        while not stop():
            try:
                if log_id is not None:
                    page = self._http.get("/v1/events", params={"after": after, "limit": 1})
                    page.raise_for_status()
                    held = wire.EventPage.model_validate_json(page.content)
                    if held.log != log_id:
                        raise LogStartedOver(held.log, held.head)
                with connect_sse(
                    self._http,
                    "GET",
                    "/v1/events/stream",
                    params={"after": after},
                    timeout=httpx.Timeout(10.0, read=60.0),
                ) as source:
                    source.response.raise_for_status()
                    self._stream = source.response
                    log.info("following the backend's events after seq %d", after)
                    backoff = 0.5
                    for sse in source.iter_sse():
                        if stop():
                            return
                        self.last_heard = time.time()
                        if not sse.data or sse.event in ("ping", ""):
                            continue
                        event = wire.Event.model_validate_json(sse.data)
                        after = event.seq
                        yield event
            except (httpx.HTTPError, ValueError, RuntimeError) as exc:  # RuntimeError: closed by stop()
                if stop():
                    return
                log.warning("backend unreachable (%s); retrying in %.1f s", exc, backoff)
                time.sleep(backoff)
                backoff = min(backoff * 2, max_backoff_s)
