"""The daemon's settings as ROS parameters of its node: declared with their descriptions and
ranges, readable with ``ros2 param``, set from ``--ros-args -p name:=value`` or a parameters YAML
(``--ros-args --params-file F``). Precedence, highest first: ROS parameters, flags, MRPOS_*
variables, the ``--config`` file — ROS's own rule that an override beats a declared default, with
the pip path's settings as those defaults. The token is never a parameter: any node on the ROS
graph can read parameters."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, get_args

import annotated_types
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node

from .config import DaemonSettings

NODE_NAME = "mrpos_daemon"
SECRET = frozenset({"token", "token_file"})  # from a file or the environment, never the graph
NO_ROS = frozenset({"kachaka_target", "kachaka_pass_m"})  # the Kachaka mode has no ROS node to hold it


_LOW = (annotated_types.Gt, annotated_types.Ge)
_HIGH = (annotated_types.Le, annotated_types.Lt)


def _descriptor(name: str) -> ParameterDescriptor:
    info = DaemonSettings.model_fields[name]
    choices = get_args(info.annotation) if str(info.annotation).startswith("typing.Literal") else ()
    d = ParameterDescriptor(
        name=name,
        description=info.description or name,
        read_only=True,  # read once at start: a change takes a restart, and says so by refusing
        dynamic_typing=info.annotation in (float, int),  # "-p target_x:=1" is as good as 1.0
    )
    if choices:
        d.additional_constraints = "one of: " + ", ".join(choices)
    low = next((getattr(m, "gt", None) or getattr(m, "ge", None) for m in info.metadata if isinstance(m, _LOW)), None)
    high = next((getattr(m, "le", None) or getattr(m, "lt", None) for m in info.metadata if isinstance(m, _HIGH)), None)
    if info.annotation is float and (low is not None or high is not None):
        d.floating_point_range = [
            FloatingPointRange(from_value=float(low or 0.0), to_value=float(high or 1e9), step=0.0)
        ]
    return d


def _ros_value(value: Any) -> Any:
    return str(value) if isinstance(value, Path) else value


def declare(node: Node, settings: DaemonSettings) -> DaemonSettings:
    """Declares every setting on ``node`` with ``settings``' values as defaults, and returns the
    settings with what the ROS overrides say instead."""
    given = {}
    for name in DaemonSettings.model_fields:
        if name in SECRET or name in NO_ROS:
            continue
        param = node.declare_parameter(name, _ros_value(getattr(settings, name)), _descriptor(name))
        given[name] = param.value
    return DaemonSettings.model_validate({**settings.model_dump(), **given})


def resolve(settings: DaemonSettings, ros_args: list[str]) -> DaemonSettings:
    """Starts ROS with ``ros_args`` (namespace, remaps, parameters) and reads the parameters as a
    short-lived node of the daemon's name would; the daemon's own node declares them again."""
    import rclpy

    if not rclpy.ok():
        rclpy.init(args=["mrpos", *ros_args])
    probe = Node(NODE_NAME)
    try:
        return declare(probe, settings)
    finally:
        probe.destroy_node()


class RosLogHandler(logging.Handler):
    """The daemon's Python log through its node's logger: on the console as ROS prints it, and on
    /rosout, where ``ros2 topic echo /rosout`` and rqt_console find it."""

    def __init__(self, node: Node):
        super().__init__()
        self._logger = node.get_logger()

    def emit(self, record: logging.LogRecord) -> None:
        try:
            text = self.format(record)
            if record.levelno >= logging.ERROR:
                self._logger.error(text)
            elif record.levelno >= logging.WARNING:
                self._logger.warning(text)
            elif record.levelno >= logging.INFO:
                self._logger.info(text)
            else:
                self._logger.debug(text)
        except Exception:  # a log line must never take the daemon down
            self.handleError(record)
