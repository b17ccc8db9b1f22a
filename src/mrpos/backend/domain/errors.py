"""Domain failures. The API maps each kind to one HTTP status and an RFC 9457 problem."""

from __future__ import annotations


class DomainError(Exception):
    """Base: a request the domain refuses; nothing is recorded."""

    def __init__(self, detail: str, **extra: object) -> None:
        super().__init__(detail)
        self.detail = detail
        self.extra = extra


class InvalidInput(DomainError):
    """Well-formed but unacceptable values (bad quaternion, name out of bounds)."""


class NotFound(DomainError):
    """The named label, beacon or event does not exist (or no longer does)."""


class Forbidden(DomainError):
    """The caller may do this kind of thing, but not to this one (a robot's daemon and another robot)."""


class Conflict(DomainError):
    """The change clashes with the current state (duplicate name, later events on a stream)."""


class VersionMismatch(DomainError):
    """The caller's expected stream version (If-Match) is not the current one."""

    def __init__(self, detail: str, *, expected: int, actual: int):
        super().__init__(detail, expected=expected, actual=actual)
        self.expected = expected
        self.actual = actual


class ConcurrencyError(DomainError):
    """Another writer appended to the stream first (unique stream/version violated)."""
