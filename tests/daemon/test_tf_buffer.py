"""The daemon's TF buffer on real tf2_msgs messages: lookups at a time, interpolated between the
two samples around it; with no time, at the latest time the whole chain knows (tf2's time 0)."""

from __future__ import annotations

import math

import pytest
from builtin_interfaces.msg import Time
from hypothesis import given
from hypothesis import strategies as st
from tf2_msgs.msg import TFMessage

from mrpos.daemon.frames import ros_yaw, yaw_quat_ros
from mrpos.daemon.ros_common import transform_stamped
from mrpos.daemon.tf_buffer import TfBuffer, slerp

S = 1_000_000_000


def tf(seconds: float, parent: str, child: str, x: float = 0.0, yaw_deg: float = 0.0) -> TFMessage:
    stamp = Time(sec=int(seconds), nanosec=round((seconds % 1) * S))
    rotation = yaw_quat_ros(math.radians(yaw_deg))
    return TFMessage(transforms=[transform_stamped(stamp, parent, child, (x, 0, 0), rotation)])


def test_a_time_between_two_samples_is_interpolated():
    buf = TfBuffer()
    buf.add(tf(1.0, "odom", "base_link", x=0.0, yaw_deg=0))
    buf.add(tf(2.0, "odom", "base_link", x=1.0, yaw_deg=90))
    found = buf.lookup("odom", "base_link", at_ns=int(1.25 * S))
    assert found is not None and found.stamp_ns == int(1.25 * S)
    assert found.transform.translation[0] == pytest.approx(0.25)
    assert math.degrees(ros_yaw(found.transform.rotation)) == pytest.approx(22.5)
    exact = buf.lookup("odom", "base_link", at_ns=2 * S)
    assert exact is not None and exact.transform.translation[0] == pytest.approx(1.0)


def test_with_no_time_the_chain_is_read_at_its_latest_common_time():
    """map -> odom is newer than odom -> base_link: the answer takes map -> odom at base_link's time,
    not its newest sample (which would put the robot where it never was)."""
    buf = TfBuffer()
    buf.add(tf(1.0, "map", "odom", x=0.0))
    buf.add(tf(3.0, "map", "odom", x=2.0))
    buf.add(tf(1.0, "odom", "base_link", x=0.0))
    buf.add(tf(2.0, "odom", "base_link", x=1.0))
    found = buf.lookup("map", "base_link")
    assert found is not None and found.stamp_ns == 2 * S
    assert found.transform.translation[0] == pytest.approx(2.0)  # 1.0 of map -> odom at t=2, then 1.0


def test_there_is_no_extrapolation():
    buf = TfBuffer()
    buf.add(tf(1.0, "odom", "base_link"))
    buf.add(tf(2.0, "odom", "base_link", x=1.0))
    assert buf.lookup("odom", "base_link", at_ns=int(2.5 * S)) is None
    assert buf.lookup("odom", "base_link", at_ns=int(0.5 * S)) is None


def test_static_links_hold_at_every_time():
    buf = TfBuffer()
    buf.add_static(tf(0.0, "base_link", "laser", x=0.2))
    buf.add(tf(5.0, "odom", "base_link", x=1.0))
    buf.add(tf(6.0, "odom", "base_link", x=2.0))
    found = buf.lookup("odom", "laser", at_ns=int(5.5 * S))
    assert found is not None and found.transform.translation[0] == pytest.approx(1.7)
    only_static = buf.lookup("base_link", "laser")
    assert only_static is not None and only_static.stamp_ns is None


def test_old_samples_leave_after_ten_seconds_and_unknown_chains_have_no_answer():
    buf = TfBuffer()
    buf.add(tf(1.0, "odom", "base_link"))
    buf.add(tf(2.0, "odom", "base_link"))
    buf.add(tf(11.5, "odom", "base_link"))  # keeps t >= 1.5
    assert buf.lookup("odom", "base_link", at_ns=int(1.5 * S)) is None  # t=1 is gone, t=2 is the oldest
    assert buf.lookup("odom", "base_link", at_ns=int(2.5 * S)) is not None
    assert buf.lookup("map", "base_link") is None
    assert buf.lookup("odom", "nowhere") is None


@given(
    st.floats(-179, 179),
    st.floats(-179, 179),
    st.floats(0, 1),
)
def test_slerp_turns_the_short_way_at_a_steady_rate(a_deg, b_deg, t):
    a, b = yaw_quat_ros(math.radians(a_deg)), yaw_quat_ros(math.radians(b_deg))
    flipped = tuple(-v for v in b)  # the same rotation as b
    turn = (b_deg - a_deg + 180) % 360 - 180  # the shorter way round
    for end in (b, flipped):
        got = math.degrees(ros_yaw(slerp(a, end, t)))
        assert (got - (a_deg + t * turn) + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-3)  # degrees
