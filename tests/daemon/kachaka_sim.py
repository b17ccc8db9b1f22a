"""A Kachaka on loopback for tests: a gRPC server from kachaka-api's own KachakaApiServicer.

It moves its pose toward each move_to_pose goal at a fixed speed and keeps the command state and
last command result the way the robot reports them. It is the Kachaka side of the wire, not the daemon.
"""

from __future__ import annotations

import math
import threading
import time
import uuid
from concurrent import futures

import grpc
from kachaka_api.generated import kachaka_api_pb2 as pb2
from kachaka_api.generated.kachaka_api_pb2_grpc import KachakaApiServicer, add_KachakaApiServicer_to_server

CANCELED_ERROR = 10001  # what this stand-in answers for a canceled command


class SimKachaka(KachakaApiServicer):
    def __init__(self, speed: float = 2.0, fail_code: int = 0):
        self.speed, self.fail_code = speed, fail_code
        self.x = self.y = self.theta = 0.0
        self.lock = threading.Lock()
        self.running: tuple[str, pb2.Command] | None = None
        self.last = (pb2.Result(success=True), pb2.Command(), "")
        self.cursor = 0
        self.commands: list[pb2.Command] = []
        self.battery_pct = 64.0
        self.outcomes: dict[str, pb2.Result] = {}  # each command's result, by its id

    def _finish(self, result: pb2.Result) -> None:
        command_id, command = self.running
        self.last = (result, command, command_id)
        self.outcomes[command_id] = result
        self.running = None
        self.cursor += 1

    def _drive(self, command_id: str, goal) -> None:
        while True:
            time.sleep(0.02)
            with self.lock:
                if self.running is None or self.running[0] != command_id:
                    return
                dx, dy = goal.x - self.x, goal.y - self.y
                d = math.hypot(dx, dy)
                step = self.speed * 0.02
                if self.fail_code and len(self.commands) and d < 0.5 * math.hypot(goal.x, goal.y) + 0.01:
                    self._finish(pb2.Result(success=False, error_code=self.fail_code))
                    return
                if d <= step:
                    self.x, self.y, self.theta = goal.x, goal.y, goal.yaw
                    self._finish(pb2.Result(success=True))
                    return
                self.x += step * dx / d
                self.y += step * dy / d

    def StartCommand(self, request, context):
        command_id = uuid.uuid4().hex
        with self.lock:
            if self.running is not None and request.cancel_all:
                self._finish(pb2.Result(success=False, error_code=CANCELED_ERROR))
            self.running = (command_id, request.command)
            self.commands.append(request.command)
            self.cursor += 1
        threading.Thread(
            target=self._drive, args=(command_id, request.command.move_to_pose_command), daemon=True
        ).start()
        return pb2.StartCommandResponse(result=pb2.Result(success=True), command_id=command_id)

    def GetCommandState(self, request, context):
        with self.lock:
            meta = pb2.Metadata(cursor=self.cursor)
            if self.running is None:
                return pb2.GetCommandStateResponse(metadata=meta, state=pb2.CommandState.COMMAND_STATE_UNSPECIFIED)
            command_id, command = self.running
            return pb2.GetCommandStateResponse(
                metadata=meta, state=pb2.CommandState.COMMAND_STATE_RUNNING, command=command, command_id=command_id
            )

    def GetLastCommandResult(self, request, context):
        with self.lock:
            result, command, command_id = self.last
            return pb2.GetLastCommandResultResponse(
                metadata=pb2.Metadata(cursor=self.cursor), result=result, command=command, command_id=command_id
            )

    def CancelCommand(self, request, context):
        with self.lock:
            command = self.running[1] if self.running else pb2.Command()
            if self.running is not None:
                self._finish(pb2.Result(success=False, error_code=CANCELED_ERROR))
        return pb2.CancelCommandResponse(result=pb2.Result(success=True), command=command)

    def GetBatteryInfo(self, request, context):
        return pb2.GetBatteryInfoResponse(
            metadata=pb2.Metadata(cursor=self.cursor),
            remaining_percentage=self.battery_pct,
            power_supply_status=pb2.PowerSupplyStatus.POWER_SUPPLY_STATUS_DISCHARGING,
        )

    def GetRobotPose(self, request, context):
        with self.lock:
            return pb2.GetRobotPoseResponse(
                metadata=pb2.Metadata(cursor=self.cursor), pose=pb2.Pose(x=self.x, y=self.y, theta=self.theta)
            )


def serve(sim: SimKachaka) -> tuple[grpc.Server, int]:
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=8))
    add_KachakaApiServicer_to_server(sim, server)
    port = server.add_insecure_port("127.0.0.1:0")
    server.start()
    return server, port
