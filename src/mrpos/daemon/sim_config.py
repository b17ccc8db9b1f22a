"""The simulated robot's settings, apart from the robot itself so that reading them needs no ROS."""

from __future__ import annotations

import math
from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class SimConfig(BaseSettings):
    """The simulated robot's settings: flags of ``mrpos sim-robot`` (generated from these fields),
    then MRPOS_SIM_* environment variables."""

    model_config = SettingsConfigDict(env_prefix="MRPOS_SIM_", extra="ignore")

    linear_speed: float = Field(0.5, gt=0, description="m/s")
    angular_speed: float = Field(1.5, gt=0, description="rad/s")
    rate_hz: float = Field(20.0, gt=0, description="control and /tf rate")
    x: float = Field(0.0, description="start x in the map, metres")
    y: float = Field(0.0, description="start y in the map, metres")
    yaw_deg: float = Field(0.0, description="start heading, degrees")
    action_name: str = Field("navigate_to_pose", description="the NavigateToPose action it serves")
    through_poses_action_name: str = Field(
        "navigate_through_poses", description="the NavigateThroughPoses action it serves (routes)"
    )
    map_frame: str = "map"
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    abort_every: int = Field(0, ge=0, description="abort every k-th goal (tests); 0 never")
    abort_code: int = Field(
        105, description="error_code of aborted goals (105: FollowPath's FAILED_TO_MAKE_PROGRESS, as in Jazzy)"
    )
    abort_msg: str = Field("", description="error_msg of aborted goals (Nav2 Jazzy leaves it empty)")
    accept_delay_s: float = Field(
        0.0, ge=0, description="wait this long before answering a goal (tests: a cancel that comes before the answer)"
    )
    goal_log: Path | None = Field(None, description="append one JSON line per goal received to this file")
    map_file: Path | None = Field(
        None,
        description="a map_server map (YAML beside its PGM): published on /map, and planned around (A*, "
        "the plan on /plan); without one it drives straight to each goal",
    )
    radius_m: float = Field(0.2, gt=0, description="how far the robot's centre keeps from obstacles, metres")
    needs_initial_pose: bool = Field(
        False,
        description="not localised until a pose comes on initialpose (as AMCL): no map -> odom, goals aborted",
    )
    battery_pct: float = Field(
        80.0, ge=0, le=100, description="what it publishes on battery_state (sensor_msgs/BatteryState), discharging"
    )
    lifecycle_active: bool = Field(
        True, description="what bt_navigator/get_state answers: active (Nav2 up) or inactive (goals rejected)"
    )

    @property
    def yaw(self) -> float:
        return math.radians(self.yaw_deg)
