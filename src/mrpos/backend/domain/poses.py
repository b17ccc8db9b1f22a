"""Pose calculation (the paper's Algorithm 3): named places + pointer clusters -> beacon poses."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import InvalidInput
from .geometry import Quat, Vec3, facing
from .pointer import Cluster, biggest_in_time_order
from .state import LabelState


class NotEnoughPlaces(InvalidInput):
    """Fewer dwell spots were pointed at than places were named."""


@dataclass(frozen=True, slots=True)
class Pose:
    position: Vec3
    rotation: Quat
    label: LabelState
    cluster: Cluster


def calculate(
    labels: list[LabelState],
    clusters: list[Cluster],
    floor_y: float = 0.0,
    spots: list[int] | None = None,
    named: int | None = None,
) -> list[Pose]:
    """Beacon i stands on the floor at the i-th of the N biggest clusters (in time order), facing label i.

    When the command also named places the room does not have (``named`` places in all, label i
    being the ``spots[i]``-th of them), the user pointed at a spot for each of those too: the
    ``named`` biggest clusters are taken and label i stands at its own spot, so that a beacon
    never lands where an unknown place was pointed at.
    """
    n = len(labels)
    if len(clusters) < n:
        raise NotEnoughPlaces(
            f"{n} place{'s were' if n != 1 else ' was'} named but the pointer rested on only "
            f"{len(clusters)} spot{'s' if len(clusters) != 1 else ''}; "
            "point at one spot per place, in the order you name them",
            pointed=len(clusters),
            named=n,
        )
    if spots is not None and named is not None and named > n and len(clusters) >= named:
        every = biggest_in_time_order(clusters, named)
        chosen = [every[k] for k in spots]
    else:
        chosen = biggest_in_time_order(clusters, n)
    poses = []
    for label, c in zip(labels, chosen, strict=True):
        position = Vec3(c.centroid.x, floor_y, c.centroid.z)
        poses.append(Pose(position, facing(position, label.position), label, c))
    return poses
