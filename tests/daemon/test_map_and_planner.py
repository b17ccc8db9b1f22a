"""Occupancy grids read as Nav2's map_server reads them, packed for the backend, and the simulated
robot's planner around their obstacles (no ROS needed)."""

import base64
import math
import zlib

import numpy as np
import pytest

from mrpos.backend.demo import DEMO_MAP, DOCK
from mrpos.daemon import occupancy, planner


def write_map(tmp_path, pixels: np.ndarray, origin=(-1.0, -2.0, 0.0), magic=b"P5", negate=0):
    h, w = pixels.shape
    if magic == b"P5":
        body = pixels.astype(np.uint8).tobytes()
    else:
        body = " ".join(str(int(v)) for v in pixels.ravel()).encode()
    (tmp_path / "m.pgm").write_bytes(magic + f"\n# a comment\n{w} {h}\n255\n".encode() + body)
    (tmp_path / "m.yaml").write_text(
        f"image: m.pgm\nresolution: 0.5\norigin: [{origin[0]}, {origin[1]}, {origin[2]}]\n"
        f"negate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"  # 205, map_saver's grey, reads unknown
    )
    return tmp_path / "m.yaml"


@pytest.mark.parametrize("magic", [b"P5", b"P2"])
def test_a_map_server_map_reads_with_row_zero_at_the_origin(tmp_path, magic):
    # image rows run top to bottom: the top row is the map's far edge (largest y)
    pixels = np.array([[0, 254, 205], [254, 254, 254]], np.uint8)  # black occupied, white free, grey unknown
    grid = occupancy.load(write_map(tmp_path, pixels, magic=magic))
    assert (grid.width, grid.height, grid.resolution) == (3, 2, 0.5)
    assert grid.cells.tolist() == [[0, 0, 0], [100, 0, -1]]
    assert grid.cell_of(-1.0 + 0.25, -2.0 + 0.75) == (1, 0)  # the top-left pixel's cell
    assert grid.centre(1, 0) == pytest.approx((-0.75, -1.25))
    assert grid.cell_of(5.0, 5.0) is None


def test_negate_flips_what_is_occupied(tmp_path):
    grid = occupancy.load(write_map(tmp_path, np.array([[0, 255]], np.uint8), negate=1))
    assert grid.cells.tolist() == [[0, 100]]


def test_a_rotated_origin_turns_the_grid():
    grid = occupancy.Grid(1.0, 2, 2, (1.0, 1.0, math.pi / 2), np.zeros((2, 2), np.int8))
    assert grid.centre(0, 0) == pytest.approx((0.5, 1.5))  # the grid's x runs along the map's +y, its y along -x
    assert grid.cell_of(0.5, 1.5) == (0, 0)


def test_packed_for_the_backend_and_a_digest_that_follows_the_cells():
    cells = np.zeros((3, 4), np.int8)
    grid = occupancy.Grid(0.05, 4, 3, (0.0, 0.0, 0.0), cells)
    body = grid.packed()
    raw = zlib.decompress(base64.b64decode(body["data"]))
    assert np.frombuffer(raw, np.int8).reshape(3, 4).tolist() == cells.tolist()
    assert body["encoding"] == "int8+zlib+base64" and body["width"] == 4 and body["height"] == 3
    changed = cells.copy()
    changed[1, 2] = 100
    assert occupancy.Grid(0.05, 4, 3, (0.0, 0.0, 0.0), changed).digest != grid.digest
    assert occupancy.Grid(0.05, 4, 3, (0.0, 0.0, 0.0), cells.copy()).digest == grid.digest


def wall_grid() -> occupancy.Grid:
    """10 x 10 m at 0.1 m, free, with a wall across the middle that leaves a gap at the top."""
    cells = np.zeros((100, 100), np.int8)
    cells[0:80, 48:52] = 100  # x 4.8..5.2, from y 0 up to 8
    return occupancy.Grid(0.1, 100, 100, (0.0, 0.0, 0.0), cells)


def test_the_plan_goes_round_the_wall_and_keeps_clear_of_it():
    grid = wall_grid()
    blocked = planner.inflate(grid, 0.3)
    path = planner.plan(grid, blocked, (2.0, 2.0), (8.0, 2.0))
    assert path[0] == (2.0, 2.0) and path[-1] == (8.0, 2.0)
    assert max(y for _, y in path) > 8.0  # through the gap
    # every leg stays off the grown wall
    for (x0, y0), (x1, y1) in zip(path, path[1:], strict=False):
        for k in range(51):
            cell = grid.cell_of(x0 + (x1 - x0) * k / 50, y0 + (y1 - y0) * k / 50)
            assert cell is not None and (not blocked[cell] or k == 0)
    assert planner.length(path) > 12.0  # the straight line would be 6 m


def test_a_straight_way_is_one_leg():
    grid = wall_grid()
    assert planner.plan(grid, planner.inflate(grid, 0.3), (1.0, 1.0), (3.0, 6.0)) == [(1.0, 1.0), (3.0, 6.0)]


@pytest.mark.parametrize(
    ("goal", "why"),
    [((5.0, 2.0), "in an obstacle"), ((12.0, 2.0), "off the map")],
)
def test_goals_it_cannot_reach_are_refused_with_a_reason(goal, why):
    grid = wall_grid()
    with pytest.raises(planner.NoPath, match=why):
        planner.plan(grid, planner.inflate(grid, 0.3), (2.0, 2.0), goal)


def test_a_walled_off_goal_has_no_path():
    grid = wall_grid()
    grid.cells[80:100, 48:52] = 100  # close the gap
    with pytest.raises(planner.NoPath, match="close it off"):
        planner.plan(grid, planner.inflate(grid, 0.3), (2.0, 2.0), (8.0, 2.0))


def test_the_demo_room_map_loads_and_every_shared_goal_is_reachable_from_the_dock():
    grid = occupancy.load(DEMO_MAP)
    blocked = planner.inflate(grid, 0.2)
    assert (grid.cells == 100).sum() > 500 and (grid.cells == 0).sum() > 10_000
    # the shared recordings' beacons, target frame (Unity x, z) -> map (z, -x)
    for x, z in [(-2.49, 1.02), (2.46, -0.68), (0.25, 3.42), (-1.78, -0.59), (1.54, 3.41)]:
        assert planner.plan(grid, blocked, DOCK, (z, -x))
