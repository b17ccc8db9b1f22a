"""How many of something each token holds open (event streams, spoken commands in progress)."""

from __future__ import annotations

from collections.abc import Callable

from .problems import Problem


class Holdings:
    def __init__(self) -> None:
        self._held: dict[str, int] = {}

    def of(self, who: str) -> int:
        return self._held.get(who, 0)

    def total(self) -> int:
        return sum(self._held.values())

    def take(self, who: str) -> Callable[[], None]:
        """One more for ``who``; the callable gives it back (once, however often it is called)."""
        self._held[who] = self.of(who) + 1
        given = False

        def give_back() -> None:
            nonlocal given
            if not given:
                given = True
                self._held[who] -= 1
                if not self._held[who]:
                    del self._held[who]

        return give_back


class StreamSlots:
    """How many event streams each token holds open: a per-token cap, so that one client's
    reconnect loop cannot take the server's file limit or its loop's time for itself."""

    def __init__(self, per_token: int):
        self.per_token = per_token
        self._open = Holdings()

    def take(self, who: str) -> Callable[[], None]:
        held = self._open.of(who)
        if held >= self.per_token:
            raise Problem(
                429,
                "too-many-streams",
                f"this token has {held} event streams open, the most it may; close one (or wait for a "
                "dropped one to be noticed) and retry",
                headers={"Retry-After": "5"},
            )
        return self._open.take(who)
