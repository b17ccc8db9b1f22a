"""Vectors and rotations in the image-target frame (Unity axes: x right, y up, z forward; metres).

Rotations are unit quaternions (x, y, z, w) in the same axes. Unity yaw is the rotation about +y,
measured from +z toward +x, which is what ``atan2(dx, dz)`` gives.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from .errors import InvalidInput


@dataclass(frozen=True, slots=True)
class Vec3:
    x: float
    y: float
    z: float

    def as_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "z": self.z}

    @classmethod
    def from_dict(cls, d: Mapping[str, float]) -> Vec3:
        return cls(float(d["x"]), float(d["y"]), float(d["z"]))


@dataclass(frozen=True, slots=True)
class Quat:
    x: float
    y: float
    z: float
    w: float

    def as_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "z": self.z, "w": self.w}

    @classmethod
    def from_dict(cls, d: Mapping[str, float]) -> Quat:
        return cls(float(d["x"]), float(d["y"]), float(d["z"]), float(d["w"]))


IDENTITY = Quat(0.0, 0.0, 0.0, 1.0)

# A quaternion none of whose components reaches this carries no usable direction; normalising it
# would amplify noise. (The API's schema states the same bound: wire.Quaternion.)
MIN_QUAT_COMPONENT = 1e-6


def normalised(q: Quat) -> Quat:
    """The unit quaternion pointing the same way as ``q``; refuses zero or non-finite input.

    Divided by its largest component first: squaring components above ~1.3e154 overflows to
    infinity, and the result would be (0, 0, 0, 0), which is no rotation at all.
    """
    parts = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(p) for p in parts):
        raise InvalidInput("rotation must have finite components")
    largest = max(abs(p) for p in parts)
    if largest < MIN_QUAT_COMPONENT:
        raise InvalidInput("rotation must be a non-zero quaternion (x, y, z, w)")
    scaled = [p / largest for p in parts]
    norm = math.sqrt(sum(p * p for p in scaled))
    return Quat(*(p / norm for p in scaled))


def yaw_quat(yaw_rad: float) -> Quat:
    """Rotation by ``yaw_rad`` about +y (Unity yaw: 0 faces +z, +pi/2 faces +x)."""
    half = yaw_rad / 2.0
    return Quat(0.0, math.sin(half), 0.0, math.cos(half))


def yaw_of(q: Quat) -> float:
    """Unity yaw (radians) of the direction that ``q`` turns +z into, projected on the floor."""
    # Forward vector = q * (0, 0, 1) * q^-1, then the heading of its floor-plane part.
    fx = 2.0 * (q.x * q.z + q.w * q.y)
    fz = 1.0 - 2.0 * (q.x * q.x + q.y * q.y)
    return math.atan2(fx, fz)


def facing(origin: Vec3, target: Vec3) -> Quat:
    """Yaw-only rotation at ``origin`` that faces ``target`` across the floor (x-z plane)."""
    dx, dz = target.x - origin.x, target.z - origin.z
    if math.hypot(dx, dz) < 1e-9:
        raise InvalidInput("a beacon cannot face a label at its own floor position")
    return yaw_quat(math.atan2(dx, dz))
