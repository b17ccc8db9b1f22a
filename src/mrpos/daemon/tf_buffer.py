"""A small TF buffer: what MRPoS needs of tf2_ros, which has no PyPI wheel.

It keeps a few seconds of each parent -> child transform from /tf and the timeless ones from
/tf_static, and looks a chain up at a given time, interpolating each link between the two
samples around it (linear in translation, slerp in rotation) as tf2 does. Asked for no time, it
answers at the latest time every link of the chain knows (tf2's "time 0"), so a fast odom -> base
link is not combined with a map -> odom from a different moment. Like tf2, it does not
extrapolate: a time outside what a link holds has no answer.

Where the system's ROS has tf2_ros, ``tf2_ros.Buffer`` + ``TransformListener`` do the same and more
(docs/robots.md).
"""

from __future__ import annotations

import bisect
import math
import threading
from dataclasses import dataclass, field
from typing import Any

from .frames import Quat, Transform, Vec

CACHE_NS = 10_000_000_000  # tf2's default cache: 10 s of each link
_MAX_HOPS = 32


def slerp(a: Quat, b: Quat, t: float) -> Quat:
    """The rotation a fraction t of the way from a to b, along the shorter arc."""
    dot = sum(x * y for x, y in zip(a, b, strict=True))
    if dot < 0.0:  # q and -q are one rotation: turn the short way
        b, dot = (-b[0], -b[1], -b[2], -b[3]), -dot
    if dot > 0.9995:  # nearly equal: the normalised lerp is exact enough and stays finite
        mixed = [x + t * (y - x) for x, y in zip(a, b, strict=True)]
    else:
        theta = math.acos(dot)
        sa, sb = math.sin((1 - t) * theta), math.sin(t * theta)
        mixed = [(sa * x + sb * y) for x, y in zip(a, b, strict=True)]
    n = math.sqrt(sum(x * x for x in mixed))
    return (mixed[0] / n, mixed[1] / n, mixed[2] / n, mixed[3] / n)


def interpolate(a: Transform, b: Transform, t: float) -> Transform:
    (ax, ay, az), (bx, by, bz) = a.translation, b.translation
    p: Vec = (ax + t * (bx - ax), ay + t * (by - ay), az + t * (bz - az))
    return Transform(p, slerp(a.rotation, b.rotation, t))


@dataclass
class _Link:
    parent: str
    static: Transform | None = None
    stamps: list[int] = field(default_factory=list)  # nanoseconds, ascending
    samples: list[Transform] = field(default_factory=list)

    def add(self, stamp_ns: int, tf: Transform) -> None:
        i = bisect.bisect_left(self.stamps, stamp_ns)
        if i < len(self.stamps) and self.stamps[i] == stamp_ns:
            self.samples[i] = tf  # a re-send of one moment replaces it
        else:
            self.stamps.insert(i, stamp_ns)
            self.samples.insert(i, tf)
        drop = bisect.bisect_left(self.stamps, self.stamps[-1] - CACHE_NS)
        if drop:
            del self.stamps[:drop], self.samples[:drop]

    def newest(self) -> int | None:
        return None if self.static is not None else self.stamps[-1]

    def at(self, stamp_ns: int | None) -> Transform | None:
        if self.static is not None:
            return self.static
        if stamp_ns is None:
            return self.samples[-1]
        i = bisect.bisect_left(self.stamps, stamp_ns)
        if i < len(self.stamps) and self.stamps[i] == stamp_ns:
            return self.samples[i]
        if i == 0 or i == len(self.stamps):
            return None  # before the oldest or after the newest: tf2 does not extrapolate either
        t0, t1 = self.stamps[i - 1], self.stamps[i]
        return interpolate(self.samples[i - 1], self.samples[i], (stamp_ns - t0) / (t1 - t0))


@dataclass(frozen=True)
class Lookup:
    transform: Transform
    stamp_ns: int | None  # the moment it holds for; None when every link is static


class TfBuffer:
    def __init__(self) -> None:
        self._links: dict[str, _Link] = {}
        self._lock = threading.Lock()

    def add(self, msg: Any, static: bool = False) -> None:
        """Every transform of a tf2_msgs/TFMessage."""
        with self._lock:
            for t in msg.transforms:
                tr, ro = t.transform.translation, t.transform.rotation
                tf = Transform((tr.x, tr.y, tr.z), (ro.x, ro.y, ro.z, ro.w))
                link = self._links.get(t.child_frame_id)
                if link is None or link.parent != t.header.frame_id:
                    link = self._links[t.child_frame_id] = _Link(t.header.frame_id)  # a frame re-parented
                if static:
                    link.static, link.stamps, link.samples = tf, [], []
                else:
                    link.static = None
                    link.add(t.header.stamp.sec * 1_000_000_000 + t.header.stamp.nanosec, tf)

    def add_static(self, msg: Any) -> None:
        self.add(msg, static=True)

    def lookup(self, parent: str, child: str, at_ns: int | None = None) -> Lookup | None:
        """parent <- child at ``at_ns`` (nanoseconds of the ROS clock), or at the latest time the
        whole chain knows; None when the chain is not connected or that time is not covered."""
        with self._lock:
            chain: list[_Link] = []
            frame = child
            while frame != parent:
                link = self._links.get(frame)
                if link is None or len(chain) >= _MAX_HOPS:
                    return None
                chain.append(link)
                frame = link.parent
            if at_ns is None:
                newest = [n for n in (link.newest() for link in chain) if n is not None]
                at_ns = min(newest) if newest else None
            result = Transform()
            for link in chain:
                tf = link.at(at_ns)
                if tf is None:
                    return None
                result = tf.compose(result)
            return Lookup(result, at_ns)
