"""The daemon's tests. Those marked ``ros`` run real rclpy processes (see tests/support/ros.py)."""

from tests.support.ros import World, make_world, stop_world  # noqa: F401  (the daemon tests' helpers)
