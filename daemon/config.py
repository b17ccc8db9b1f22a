"""The daemon's configuration: a file (TOML or JSON), MRPOS_* environment variables, then flags."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from .frames import Colocalization, Transform, yaw_quat_ros


class DaemonSettings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="MRPOS_", extra="ignore")

    backend: str = Field("http://127.0.0.1:8000", description="the MRPoS backend's base URL")
    token: str = Field("", description="a daemon-role token (mrpos token create --role daemon)")
    ca_file: str = Field("", description="a certificate to trust for an https backend (mrpos serve --tls makes one)")
    robot_id: str = Field("robot-1", pattern=r"^[A-Za-z0-9_.-]{1,64}$")
    navigation: str = Field("nav2", pattern="^(nav2|goal_pose|kachaka)$", description="how goals reach the robot")
    kachaka_target: str = Field("100.94.1.1:26400", description="the Kachaka's gRPC address (kachaka mode)")
    action_name: str = "navigate_to_pose"
    goal_topic: str = "/goal_pose"
    map_frame: str = "map"
    base_frame: str = "base_link"
    target_frame: str = "mrpos_target"
    # Co-localization map <- image target, ROS axes: translation (m) and yaw (degrees) about +z.
    target_x: float = 0.0
    target_y: float = 0.0
    target_z: float = 0.0
    target_yaw_deg: float = 0.0
    cursor_file: Path = Field(Path("mrpos-daemon.cursor.json"), description="where the stream position is kept")
    pose_rate_hz: float = Field(5.0, gt=0, le=5.0)
    progress_rate_hz: float = Field(1.0, gt=0, le=1.0)
    reconnect_max_s: float = Field(10.0, gt=0)

    @field_validator("backend")
    @classmethod
    def _no_trailing_slash(cls, v: str) -> str:
        return v.rstrip("/")

    def colocalization(self) -> Colocalization:
        return Colocalization(
            Transform((self.target_x, self.target_y, self.target_z), yaw_quat_ros(math.radians(self.target_yaw_deg)))
        )


def load(config_file: Path | None, **flags) -> DaemonSettings:
    """File values, overridden by environment variables, overridden by flags that were given."""
    values: dict = {}
    if config_file is not None:
        text = config_file.read_text()
        values = tomllib.loads(text) if config_file.suffix == ".toml" else json.loads(text)
    env = DaemonSettings()
    merged = {**values, **{k: v for k, v in env.model_dump().items() if k in env.model_fields_set}}
    merged.update({k: v for k, v in flags.items() if v is not None})
    return DaemonSettings(**merged)
