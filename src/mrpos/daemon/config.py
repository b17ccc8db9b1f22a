"""The daemon's configuration, from pydantic-settings' own sources. Highest first: command-line
flags (``mrpos daemon --robot-id ...``, generated from these fields), MRPOS_* environment
variables, then a TOML or JSON file (``--config``). A new setting is one field here."""

from __future__ import annotations

import math
from contextvars import ContextVar
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator
from pydantic_settings import (
    BaseSettings,
    CliSettingsSource,
    JsonConfigSettingsSource,
    PydanticBaseSettingsSource,
    SettingsConfigDict,
    TomlConfigSettingsSource,
)

from .frames import Colocalization, Transform, yaw_quat_ros

# The file named by --config, for the one load that reads it (a source is chosen per class, not per call).
_CONFIG_FILE: ContextVar[Path | None] = ContextVar("mrpos_daemon_config_file", default=None)


class DaemonSettings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="MRPOS_", extra="ignore")

    backend: str = Field("http://127.0.0.1:8000", description="the MRPoS backend's base URL")
    token: str = Field("", description="a daemon-role token (mrpos token create --role daemon --name NAME)")
    token_file: Path | None = Field(
        None, description="a file holding the token (read when --token and MRPOS_TOKEN are not given); keep it 0600"
    )
    ca_file: str = Field("", description="a certificate to trust for an https backend (mrpos serve --tls makes one)")
    robot_id: str = Field("robot-1", pattern=r"^[A-Za-z0-9_.-]{1,64}$", description="this robot's name in the API")
    navigation: Literal["nav2", "goal_pose", "kachaka"] = Field(
        "nav2",
        description="nav2: NavigateToPose with status; goal_pose: publish a PoseStamped, status 'sent' only; "
        "kachaka: the Kachaka's gRPC API, no ROS",
    )
    kachaka_target: str = Field("100.94.1.1:26400", description="the Kachaka's gRPC address host:port (kachaka mode)")
    kachaka_pass_m: float = Field(
        0.3, ge=0, le=2, description="a route's stop counts as passed this near (kachaka mode); 0: halt at each"
    )
    action_name: str = Field("navigate_to_pose", description="Nav2's NavigateToPose action")
    through_poses_action_name: str = Field(
        "navigate_through_poses", description="Nav2's NavigateThroughPoses action, for routes"
    )
    goal_topic: str = Field("goal_pose", description="the topic of goal_pose mode (relative: in the node's namespace)")
    map_frame: str = Field("map", description="the robot's map frame")
    base_frame: str = Field("base_link", description="the robot's base frame")
    target_frame: str = Field("mrpos_target", description="the image target's frame on /tf_static")
    # Co-localization map <- image target, ROS axes: translation (m) and yaw (degrees) about +z.
    target_x: float = Field(0.0, description="the image target in the map: x, metres (ROS axes)")
    target_y: float = Field(0.0, description="the image target in the map: y, metres")
    target_z: float = Field(0.0, description="the image target in the map: z, metres")
    target_yaw_deg: float = Field(0.0, description="the image target in the map: yaw about +z, degrees")
    cursor_file: Path = Field(Path("mrpos-daemon.cursor.json"), description="where the stream position is kept")
    pose_rate_hz: float = Field(5.0, gt=0, le=5.0, description="robot pose reports per second")
    progress_rate_hz: float = Field(1.0, gt=0, le=1.0, description="progress reports per second while driving")
    map_topic: str = Field("map", description="the robot's map (nav_msgs/OccupancyGrid, transient local); '' for none")
    plan_topic: str = Field("plan", description="the robot's planned path (nav_msgs/Path, Nav2's); '' for none")
    path_rate_hz: float = Field(2.0, gt=0, le=2.0, description="planned-path reports per second at most")
    battery_topic: str = Field(
        "battery_state", description="the robot's battery (sensor_msgs/BatteryState); '' for none"
    )
    markers_topic: str = Field(
        "mrpos_beacons", description="the live beacons for RViz (visualization_msgs/MarkerArray, latched); '' for none"
    )
    lifecycle_node: str = Field(
        "bt_navigator", description="the Nav2 node whose lifecycle state says Nav2 is active (nav2 mode); '' for none"
    )
    map_check_s: float = Field(10.0, gt=0, description="how often to check that the backend still has this map")
    reconnect_max_s: float = Field(10.0, gt=0, description="longest wait between reconnections to the backend")
    footprint_radius_m: float = Field(
        0.2, ge=0, le=5, description="how far the robot's centre keeps from obstacles: goals closer are refused"
    )

    @classmethod
    def settings_customise_sources(
        cls,
        settings_cls: type[BaseSettings],
        init_settings: PydanticBaseSettingsSource,
        env_settings: PydanticBaseSettingsSource,
        dotenv_settings: PydanticBaseSettingsSource,
        file_secret_settings: PydanticBaseSettingsSource,
    ) -> tuple[PydanticBaseSettingsSource, ...]:
        path = _CONFIG_FILE.get()
        if path is None:
            return init_settings, env_settings
        file_source = TomlConfigSettingsSource if path.suffix == ".toml" else JsonConfigSettingsSource
        return init_settings, env_settings, file_source(settings_cls, path)

    @model_validator(mode="after")
    def _token_from_file(self) -> DaemonSettings:
        if not self.token and self.token_file is not None:
            try:
                self.token = self.token_file.read_text().strip()
            except OSError as exc:
                raise ValueError(f"token_file {self.token_file}: {exc.strerror}") from None
            if not self.token:
                raise ValueError(
                    f"token_file {self.token_file} is empty: put the robot's daemon token in it "
                    "(mrpos token create --role daemon --name NAME --robot ROBOT_ID)"
                )
        return self

    @field_validator("backend")
    @classmethod
    def _no_trailing_slash(cls, v: str) -> str:
        return v.rstrip("/")

    def colocalization(self) -> Colocalization:
        return Colocalization(
            Transform((self.target_x, self.target_y, self.target_z), yaw_quat_ros(math.radians(self.target_yaw_deg)))
        )


def load(config_file: Path | None = None, cli: CliSettingsSource[Any] | None = None, **values: Any) -> DaemonSettings:
    """Settings from the flags ``cli`` parsed (and ``values`` given in code), the environment and
    ``config_file``, in that order of precedence."""
    if config_file is not None and not config_file.is_file():
        raise FileNotFoundError(f"no daemon configuration file {config_file}")
    reset = _CONFIG_FILE.set(config_file)
    try:
        return DaemonSettings(_cli_settings_source=cli, **{k: v for k, v in values.items() if v is not None})
    finally:
        _CONFIG_FILE.reset(reset)
