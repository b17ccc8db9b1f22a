"""``ros2 run mrpos_ros daemon …`` and ``ros2 run mrpos_ros sim_robot …``: ``mrpos daemon`` and
``mrpos sim-robot`` with the arguments ros2 run and launch files pass (``--ros-args …`` included)."""

from __future__ import annotations

import sys


def _mrpos(command: str) -> None:
    try:
        from mrpos.backend.cli import main
    except ImportError:
        sys.exit(
            "mrpos_ros: the mrpos Python distribution is not importable here; install it into the "
            "Python ROS uses (pip install mrpos, or the repository's ops/setup.sh and its .venv)"
        )
    main([command, *sys.argv[1:]])


def daemon() -> None:
    _mrpos("daemon")


def sim_robot() -> None:
    _mrpos("sim-robot")
