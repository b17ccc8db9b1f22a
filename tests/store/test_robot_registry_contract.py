"""Every robot registry keeps the same promises — one server's memory, the shared table on SQLite
and on PostgreSQL: the latest pose, map, path and condition per robot, a map listed without its cells."""

import time

import pytest

from mrpos.backend.domain.geometry import Quat, Vec3
from mrpos.backend.domain.robots import RobotCondition, RobotMap, RobotPath
from mrpos.backend.services.robots import MemoryRobotRegistry
from mrpos.backend.store import migrate
from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.robot_poses import TableRobotRegistry


@pytest.fixture(params=["memory", "sqlite", "postgresql"])
def registry(request, tmp_path):
    if request.param == "memory":
        yield MemoryRobotRegistry()
        return
    if request.param == "sqlite":
        url = str(tmp_path / "r.db")
    else:
        url = request.getfixturevalue("pg_url")
    migrate.upgrade(url)
    engine = make_engine(url)
    yield TableRobotRegistry(engine)
    engine.dispose()


def a_map(robot_id: str, digest: str, data: str = "eJxjYAAAAAQAAQ==") -> RobotMap:
    return RobotMap(
        robot_id, "map", 0.05, 2, 2, (-1.0, -2.0, 0.25), data, (Vec3(0.5, 0, 0), Quat(0, 0, 0, 1)), digest, time.time()
    )


def test_the_latest_pose_per_robot(registry):
    registry.report("b", Vec3(1, 0, 2), Quat(0, 0, 0, 1))
    registry.report("a", Vec3(0, 0, 0), Quat(0, 0, 0, 1))
    registry.report("b", Vec3(3, 0, 4), Quat(0, 0, 0, 1))
    poses = registry.all()
    assert [p.robot_id for p in poses] == ["a", "b"] and poses[1].position == Vec3(3, 0, 4)


def test_the_latest_map_whole_by_robot_and_listed_without_its_cells(registry):
    assert registry.map("r1") is None and registry.map_digests() == {}
    registry.report_map(a_map("r1", "d1"))
    registry.report_map(a_map("r1", "d2", data="eJxjYGBgAAAABQAB"))
    registry.report_map(a_map("r2", "d3"))
    whole = registry.map("r1")
    assert whole.digest == "d2" and whole.data == "eJxjYGBgAAAABQAB" and whole.origin == (-1.0, -2.0, 0.25)
    assert whole.map_from_target == (Vec3(0.5, 0, 0), Quat(0, 0, 0, 1))
    listed = registry.map_digests()
    assert set(listed) == {"r1", "r2"} and listed["r1"].digest == "d2"
    if not isinstance(registry, MemoryRobotRegistry):  # the table leaves the cells behind
        assert listed["r1"].data == ""


def test_the_latest_path_per_robot(registry):
    registry.report_path(RobotPath("r1", "map", ((0.0, 0.0), (1.0, 2.0)), time.time()))
    registry.report_path(RobotPath("r1", "map", ((5.0, 5.0),), time.time()))
    assert registry.paths()["r1"].points == ((5.0, 5.0),)


def test_the_latest_condition_per_robot_with_what_it_did_not_say_left_unknown(registry):
    assert registry.conditions() == {}
    registry.report_condition(RobotCondition("r1", 100.0, localised=False, battery_pct=50.0))
    registry.report_condition(RobotCondition("r1", 101.0, localised=True, navigation_ready=True, charging=True))
    registry.report_condition(RobotCondition("r2", 102.0, docked=True))
    got = registry.conditions()
    assert got["r1"] == RobotCondition("r1", 101.0, localised=True, navigation_ready=True, charging=True)
    assert got["r2"].docked is True and got["r2"].battery_pct is None
