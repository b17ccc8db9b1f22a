import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mrpos.backend.domain.errors import InvalidInput
from mrpos.backend.domain.geometry import Quat, Vec3, facing, normalised, yaw_of, yaw_quat

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)


def forward(q: Quat) -> tuple[float, float]:
    """Where +z ends up on the floor after rotating by q (x, z)."""
    return 2 * (q.x * q.z + q.w * q.y), 1 - 2 * (q.x * q.x + q.y * q.y)


@pytest.mark.parametrize(
    "target, yaw_deg",
    [
        (Vec3(0, 0, 1), 0.0),  # straight ahead (+z)
        (Vec3(1, 0, 0), 90.0),  # right (+x)
        (Vec3(0, 0, -1), 180.0),
        (Vec3(-1, 0, 0), -90.0),
        (Vec3(1, 0, 1), 45.0),  # quadrant +x +z
        (Vec3(1, 0, -1), 135.0),  # +x -z
        (Vec3(-1, 0, -1), -135.0),  # -x -z
        (Vec3(-1, 0, 1), -45.0),  # -x +z
    ],
)
def test_facing_gives_unity_yaw_toward_target_in_every_quadrant(target, yaw_deg):
    q = facing(Vec3(0, 0, 0), target)
    assert math.remainder(math.degrees(yaw_of(q)) - yaw_deg, 360.0) == pytest.approx(0.0, abs=1e-9)
    fx, fz = forward(q)
    assert fx == pytest.approx(target.x / math.hypot(target.x, target.z), abs=1e-12)
    assert fz == pytest.approx(target.z / math.hypot(target.x, target.z), abs=1e-12)
    assert q.x == 0 and q.z == 0  # yaw only: the beacon stands upright


def test_facing_ignores_height_of_the_label():
    assert facing(Vec3(0, 0, 0), Vec3(1, 2.5, 1)) == facing(Vec3(0, 0, 0), Vec3(1, 0, 1))


def test_facing_a_label_at_the_same_floor_spot_is_refused():
    with pytest.raises(InvalidInput):
        facing(Vec3(1, 0, 1), Vec3(1, 3, 1))


@given(finite, finite, finite, finite)
def test_normalised_is_unit_length_or_refused(x, y, z, w):
    q = Quat(x, y, z, w)
    if math.sqrt(x * x + y * y + z * z + w * w) < 1e-6:
        with pytest.raises(InvalidInput):
            normalised(q)
    else:
        n = normalised(q)
        assert math.sqrt(n.x**2 + n.y**2 + n.z**2 + n.w**2) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("bad", [Quat(0, 0, 0, 0), Quat(math.nan, 0, 0, 1), Quat(0, math.inf, 0, 1)])
def test_normalised_refuses_zero_and_non_finite(bad):
    with pytest.raises(InvalidInput):
        normalised(bad)


@given(st.floats(min_value=-math.pi + 1e-9, max_value=math.pi - 1e-9))
def test_yaw_round_trips_through_quaternion(yaw):
    q = yaw_quat(yaw)
    assert yaw_of(q) == pytest.approx(yaw, abs=1e-9)
    assert q.x**2 + q.y**2 + q.z**2 + q.w**2 == pytest.approx(1.0)
