"""Frames: the image target in Unity axes (API) and the robot's map in ROS axes (REP 103).

Unity: x right, y up, z forward. ROS: x forward, y left, z up. As ROS-TCP-Connector converts:
position (x, y, z) -> (z, -x, y) and quaternion (x, y, z, w) -> (z, -x, y, -w), so a yaw of theta
about Unity's +y is a yaw of -theta about ROS's +z. The co-localization ``map <- target`` places
the image target in the map (default identity: the target is the map origin, as in the paper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # x, y, z, w


def unity_to_ros_position(p: Vec) -> Vec:
    x, y, z = p
    return (z, -x, y)


def ros_to_unity_position(p: Vec) -> Vec:
    x, y, z = p
    return (-y, z, x)


def unity_to_ros_rotation(q: Quat) -> Quat:
    x, y, z, w = q
    return (z, -x, y, -w)


def ros_to_unity_rotation(q: Quat) -> Quat:
    x, y, z, w = q
    return (-y, z, x, -w)


def quat_multiply(a: Quat, b: Quat) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_conjugate(q: Quat) -> Quat:
    return (-q[0], -q[1], -q[2], q[3])


def rotate(q: Quat, v: Vec) -> Vec:
    x, y, z, _ = quat_multiply(quat_multiply(q, (v[0], v[1], v[2], 0.0)), quat_conjugate(q))
    return (x, y, z)


def yaw_quat_ros(yaw: float) -> Quat:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def ros_yaw(q: Quat) -> float:
    x, y, z, w = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


@dataclass(frozen=True)
class Transform:
    """A rigid transform in ROS axes: a point p in the child frame is rotation * p + translation in the parent."""

    translation: Vec = (0.0, 0.0, 0.0)
    rotation: Quat = (0.0, 0.0, 0.0, 1.0)

    def apply(self, position: Vec, rotation: Quat) -> tuple[Vec, Quat]:
        p = rotate(self.rotation, position)
        return (
            (p[0] + self.translation[0], p[1] + self.translation[1], p[2] + self.translation[2]),
            quat_multiply(self.rotation, rotation),
        )

    def inverse(self) -> Transform:
        inv = quat_conjugate(self.rotation)
        t = rotate(inv, self.translation)
        return Transform((-t[0], -t[1], -t[2]), inv)

    def compose(self, child: Transform) -> Transform:
        """self * child: parent <- self.child_frame <- child.child_frame."""
        translation, rotation = self.apply(child.translation, child.rotation)
        return Transform(translation, rotation)


@dataclass(frozen=True)
class Colocalization:
    """Where the image target sits in the robot's map: map <- target, in ROS axes."""

    map_from_target: Transform = Transform()

    def target_to_map(self, position_unity: Vec, rotation_unity: Quat) -> tuple[Vec, Quat]:
        """A pose from the API (target frame, Unity axes) as a pose in the map (ROS axes)."""
        return self.map_from_target.apply(unity_to_ros_position(position_unity), unity_to_ros_rotation(rotation_unity))

    def map_to_target(self, position_ros: Vec, rotation_ros: Quat) -> tuple[Vec, Quat]:
        """A map pose (ROS axes) as the API speaks it (target frame, Unity axes)."""
        p, q = self.map_from_target.inverse().apply(position_ros, rotation_ros)
        return ros_to_unity_position(p), ros_to_unity_rotation(q)
