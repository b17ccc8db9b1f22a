import math
from itertools import pairwise

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrpos.backend.domain.geometry import Vec3, yaw_of
from mrpos.backend.domain.pointer import D_TH, Cluster, Sample, biggest_in_time_order, cluster
from mrpos.backend.domain.poses import NotEnoughPlaces, calculate
from mrpos.backend.domain.state import LabelState


def label(name: str, x: float, z: float, y: float = 0.5) -> LabelState:
    return LabelState(
        id=name,
        name=name,
        aliases=(),
        position=Vec3(x, y, z),
        version=1,
        deleted=False,
        created_by="t",
        created_seq=1,
        updated_seq=1,
        created_at="",
        updated_at="",
    )


def trace(spots, dwell=15, transit=4, jitter=0.02, seed=0):
    """Samples every 0.1 s: a dwell of ``dwell`` samples on each spot, ``transit`` samples between."""
    import random

    rng = random.Random(seed)
    out, t = [], 0.0
    for i, (x, z) in enumerate(spots):
        if i:
            px, pz = spots[i - 1]
            for k in range(1, transit + 1):
                f = k / (transit + 1)
                out.append(Sample(t, px + (x - px) * f, 0.0, pz + (z - pz) * f))
                t += 0.1
        for _ in range(dwell):
            out.append(Sample(t, x + rng.uniform(-jitter, jitter), 0.0, z + rng.uniform(-jitter, jitter)))
            t += 0.1
    return out


spot = st.tuples(st.floats(-4, 4), st.floats(-4, 4))


@settings(max_examples=200, deadline=None)
@given(st.lists(spot, min_size=1, max_size=4), st.integers(8, 30), st.integers(0, 2**16))
def test_dwells_become_the_biggest_clusters_in_the_order_pointed(spots, dwell, seed):
    # spots far enough apart that a transit sample cannot sit inside two dwells
    if any(math.dist(a, b) < 1.0 for i, a in enumerate(spots) for b in spots[i + 1 :]):
        return
    samples = trace(spots, dwell=dwell, seed=seed)
    clusters = cluster(samples)
    assert sum(c.size for c in clusters) == len(samples)
    assert all(a.t_last < b.t_first for a, b in pairwise(clusters))
    chosen = biggest_in_time_order(clusters, len(spots))
    for c, (x, z) in zip(chosen, spots, strict=True):
        assert c.size >= dwell - 1
        assert math.hypot(c.centroid.x - x, c.centroid.z - z) < 0.03


def test_distance_threshold_edges():
    base = [Sample(0.0, 0, 0, 0)]
    assert len(cluster(base + [Sample(0.1, D_TH, 0, 0)])) == 1  # exactly D_th joins
    assert len(cluster(base + [Sample(0.1, D_TH + 1e-6, 0, 0)])) == 2
    assert len(cluster(base + [Sample(0.1, 0.1, 0, 0)], d_th=0.05)) == 2  # configurable
    assert cluster([]) == []
    # height does not split a dwell: the pointer is on the floor, x-z is what counts
    assert len(cluster(base + [Sample(0.1, 0.0, 1.0, 0.0)])) == 1


def test_running_mean_centroid_and_times():
    [c] = cluster([Sample(0.0, 0, 0, 0), Sample(0.1, 0.1, 0, 0), Sample(0.2, 0.05, 0, 0.1)])
    assert c.size == 3 and c.t_first == 0.0 and c.t_last == 0.2
    assert c.centroid.x == pytest.approx(0.05) and c.centroid.z == pytest.approx(0.1 / 3)


def test_biggest_in_time_order_breaks_size_ties_by_time():
    cs = [Cluster(5, Vec3(0, 0, 0), 0, 1), Cluster(9, Vec3(1, 0, 0), 2, 3), Cluster(5, Vec3(2, 0, 0), 4, 5)]
    assert biggest_in_time_order(cs, 2) == [cs[0], cs[1]]
    assert biggest_in_time_order(cs, 1) == [cs[1]]


@pytest.mark.parametrize("lx, lz, yaw", [(1, 1, 45), (1, -1, 135), (-1, -1, -135), (-1, 1, -45)])
def test_poses_face_labels_in_all_four_quadrants_and_stand_on_the_floor(lx, lz, yaw):
    c = Cluster(10, Vec3(0.0, 0.02, 0.0), 0, 1)
    [p] = calculate([label("x", lx, lz)], [c], floor_y=-0.1)
    assert p.position == Vec3(0.0, -0.1, 0.0)
    assert math.degrees(yaw_of(p.rotation)) == pytest.approx(yaw)
    q = p.rotation
    assert q.x**2 + q.y**2 + q.z**2 + q.w**2 == pytest.approx(1.0)


def test_beacon_i_gets_cluster_i_of_the_biggest_in_time_order():
    small = Cluster(2, Vec3(9, 0, 9), 1.0, 1.1)
    a, b = Cluster(10, Vec3(0, 0, 0), 0.0, 0.9), Cluster(12, Vec3(3, 0, 3), 1.2, 2.0)
    got = calculate([label("first", 0, 5), label("second", 3, 9)], [a, small, b])
    assert [p.position.x for p in got] == [0, 3] and [p.label.name for p in got] == ["first", "second"]


def test_fewer_clusters_than_labels_says_how_many_of_each():
    with pytest.raises(NotEnoughPlaces) as err:
        calculate([label("a", 1, 1), label("b", 2, 2)], [Cluster(5, Vec3(0, 0, 0), 0, 1)])
    assert err.value.extra == {"pointed": 1, "named": 2}
    assert "2 places were named" in err.value.detail
