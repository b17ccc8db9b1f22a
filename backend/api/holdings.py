"""How many of something each token holds open (event streams, spoken commands in progress)."""

from __future__ import annotations

from collections.abc import Callable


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
