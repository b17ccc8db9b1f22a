"""Unity <-> ROS frames and the co-localization, on known cases (no ROS needed)."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mrpos.backend.domain.geometry import yaw_quat
from mrpos.daemon.frames import (
    Colocalization,
    Transform,
    ros_yaw,
    unity_to_ros_position,
    unity_to_ros_rotation,
    yaw_quat_ros,
)


def q_unity(yaw_deg):
    q = yaw_quat(math.radians(yaw_deg))
    return (q.x, q.y, q.z, q.w)


def test_axes_map_as_ros_tcp_connector_does():
    assert unity_to_ros_position((1.0, 2.0, 3.0)) == (3.0, -1.0, 2.0)  # right -> -left, up -> up, forward -> forward
    assert unity_to_ros_rotation((0.1, 0.2, 0.3, 0.9)) == (0.3, -0.1, 0.2, -0.9)


def test_a_beacon_facing_unity_forward_faces_ros_forward():
    _, q = Colocalization().target_to_map((0, 0, 0), q_unity(0))
    assert ros_yaw(q) == pytest.approx(0.0)


@pytest.mark.parametrize("yaw", [30.0, 90.0, -45.0, 170.0])
def test_ros_yaw_is_minus_unity_yaw(yaw):
    _, q = Colocalization().target_to_map((0, 0, 0), q_unity(yaw))
    assert math.degrees(ros_yaw(q)) == pytest.approx(-yaw)


def test_unity_right_is_ros_minus_y():
    p, _ = Colocalization().target_to_map((1.0, 0.0, 2.0), q_unity(0))
    assert p == pytest.approx((2.0, -1.0, 0.0))


def test_rotated_and_shifted_colocalization():
    # target 1 m ahead and 2 m left of the map origin, turned 90 degrees to the left
    colo = Colocalization(Transform((1.0, 2.0, 0.0), yaw_quat_ros(math.pi / 2)))
    p, q = colo.target_to_map((0.0, 0.0, 1.0), q_unity(0))  # 1 m in front of the target, facing its front
    assert p == pytest.approx((1.0, 3.0, 0.0))  # the target's forward is the map's +y
    assert math.degrees(ros_yaw(q)) == pytest.approx(90.0)


@given(
    st.tuples(*[st.floats(-10, 10)] * 3),
    st.floats(-179, 179),
    st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.just(0.0)),
    st.floats(-3.1, 3.1),
)
def test_map_to_target_inverts_target_to_map(p, yaw, t, colo_yaw):
    colo = Colocalization(Transform(t, yaw_quat_ros(colo_yaw)))
    q = q_unity(yaw)
    back_p, back_q = colo.map_to_target(*colo.target_to_map(p, q))
    assert back_p == pytest.approx(p, abs=1e-9)
    dot = sum(a * b for a, b in zip(back_q, q, strict=True))
    assert abs(dot) == pytest.approx(1.0, abs=1e-9)  # same rotation (q and -q are one rotation)
