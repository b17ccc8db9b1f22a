"""Pointer analysis (the paper's Algorithm 2): sequential clustering of floor samples.

Samples come every 0.1 s while the voice is active, in the image-target frame. A dwell on one
spot makes a big cluster; a transit between spots makes small ones. O(n), one pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .geometry import Vec3

D_TH = 0.15  # metres: the paper's threshold
# A spot the user pointed at holds the pointer for at least 0.3 s (3 samples at 10 Hz); a transit
# between spots leaves clusters of one or two samples.
DWELL_MIN = 3


@dataclass(frozen=True, slots=True)
class Sample:
    t: float
    x: float
    y: float
    z: float


@dataclass(frozen=True, slots=True)
class Cluster:
    size: int
    centroid: Vec3
    t_first: float
    t_last: float


def cluster(samples: list[Sample], d_th: float = D_TH) -> list[Cluster]:
    """Sequential clusters in time order.

    A sample joins the current cluster when it lies within ``d_th`` of the cluster's running-mean
    centroid, measured across the floor (x-z): the pointer's height is the floor's, and its noise
    must not split a dwell. Otherwise the current cluster is closed and the sample starts a new one.
    """
    out: list[Cluster] = []
    n = 0
    cx = cy = cz = 0.0
    t_first = t_last = 0.0
    for s in samples:
        if n and math.hypot(s.x - cx, s.z - cz) <= d_th:
            n += 1
            cx += (s.x - cx) / n
            cy += (s.y - cy) / n
            cz += (s.z - cz) / n
            t_last = s.t
            continue
        if n:
            out.append(Cluster(n, Vec3(cx, cy, cz), t_first, t_last))
        n, cx, cy, cz, t_first, t_last = 1, s.x, s.y, s.z, s.t, s.t
    if n:
        out.append(Cluster(n, Vec3(cx, cy, cz), t_first, t_last))
    return out


def biggest_in_time_order(clusters: list[Cluster], n: int) -> list[Cluster]:
    """The ``n`` biggest clusters, then sorted by when they began (the order things were said)."""
    # Ties in size go to the earlier cluster, so the choice never depends on sort stability.
    ranked = sorted(range(len(clusters)), key=lambda i: (-clusters[i].size, i))[:n]
    return [clusters[i] for i in sorted(ranked)]


def dwells(clusters: list[Cluster], min_size: int = DWELL_MIN) -> int:
    """How many spots the pointer rested on."""
    return sum(1 for c in clusters if c.size >= min_size)
