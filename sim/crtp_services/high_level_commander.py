"""High-level commander service, CRTP port 8: takeoff, land, stop, go-to and uploaded trajectories.

Every command is answered `[cmd, req[1], req[2], ret]`, ret being the planner's return code
(0, or EBUSY while the supervisor blocks it); the group mask is set by command 0 or by the
`hlCommander.groupmask` param when the param table carries it.
"""

from __future__ import annotations

import struct

import numpy as np

from sim.crtp_services import crtp
from sim.crtp_services.trajectory_memory import NUM_TRAJECTORY_DEFINITIONS, TYPE_POLY4D, TrajectoryDescription, TrajectoryMemory
from sim.control_stack.planner import PiecewiseTrajectory

CHANNEL_COMMAND = 0

CMD_SET_GROUP_MASK = 0
CMD_TAKEOFF = 1
CMD_LAND = 2
CMD_STOP = 3
CMD_GO_TO = 4
CMD_START_TRAJECTORY = 5
CMD_DEFINE_TRAJECTORY = 6
CMD_TAKEOFF_2 = 7
CMD_LAND_2 = 8
CMD_TAKEOFF_WITH_VELOCITY = 9
CMD_LAND_WITH_VELOCITY = 10
CMD_SPIRAL = 11
CMD_GO_TO_2 = 12
CMD_START_TRAJECTORY_2 = 13

ALL_GROUPS = 0
GROUP_MASK_PARAM = "hlCommander.groupmask"

TAKEOFF_LAND_V1 = struct.Struct("<Bff")  # group, height, duration
TAKEOFF_LAND_2 = struct.Struct("<Bff?f")  # group, height, yaw, use current yaw, duration
WITH_VELOCITY = struct.Struct("<Bf?f?f")  # group, height, height is relative, yaw, use current yaw, velocity
GO_TO_V1 = struct.Struct("<BBfffff")  # group, relative, x, y, z, yaw, duration
GO_TO_2 = struct.Struct("<BBBfffff")  # group, relative, linear, x, y, z, yaw, duration
START_TRAJECTORY_V1 = struct.Struct("<BBBBf")  # group, relative, reversed, trajectory id, time scale
START_TRAJECTORY_2 = struct.Struct("<BBBBBf")  # group, relative position, relative yaw, reversed, id, time scale
DEFINE_TRAJECTORY = struct.Struct("<BBBIB")  # id, location, type, offset, number of pieces


class HighLevelCommanderService:
    """Forwards high-level commands to the simulated planner of one drone at a time."""

    port = crtp.PORT_SETPOINT_HL

    def __init__(self, swarm: object, n_drones: int, trajectories: TrajectoryMemory):
        self.swarm = swarm
        self.trajectories = trajectories
        self.group_mask = np.zeros(n_drones, dtype=np.uint8)  # (N,) the firmware's group mask variable
        self._mask_is_param = GROUP_MASK_PARAM in swarm.params.names()
        if self._mask_is_param:
            swarm.params.on_write(GROUP_MASK_PARAM, self._on_group_mask_param)

    def _on_group_mask_param(self, drone: int, value: float) -> None:
        self.group_mask[drone] = int(value)

    def _in_group(self, drone: int, group: int) -> bool:
        return group == ALL_GROUPS or bool(group & int(self.group_mask[drone]))

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if channel != CHANNEL_COMMAND:
            raise crtp.MalformedPacket(f"high-level commander channel {channel} is not used")
        if not payload:
            raise crtp.MalformedPacket("high-level command without a command byte")
        ret = self._execute(drone, payload[0], payload[1:])
        if ret is None:
            return []  # the sim says the packet never reached the drone (its link is down)
        echo = (payload[1:3] + b"\0\0")[:2]
        return [crtp.frame(crtp.PORT_SETPOINT_HL, CHANNEL_COMMAND, bytes((payload[0],)) + echo + bytes((int(ret) & 0xFF,)))]

    def _execute(self, drone: int, command: int, body: bytes) -> int | None:
        swarm = self.swarm
        if command == CMD_SET_GROUP_MASK:
            crtp.require_length(body, 1, what="set group mask")
            self.group_mask[drone] = body[0]
            if self._mask_is_param:
                swarm.params.set_internal(drone, GROUP_MASK_PARAM, body[0])
            return 0
        if command in (CMD_TAKEOFF, CMD_LAND):
            crtp.require_length(body, TAKEOFF_LAND_V1.size, what="takeoff/land")
            group, height, duration = TAKEOFF_LAND_V1.unpack(body)
            crtp.require_finite((height, duration), "takeoff/land")
            if not self._in_group(drone, group):
                return 0
            call = swarm.hl_takeoff if command == CMD_TAKEOFF else swarm.hl_land
            return call(drone, height, 0.0, True, duration)
        if command in (CMD_TAKEOFF_2, CMD_LAND_2):
            crtp.require_length(body, TAKEOFF_LAND_2.size, what="takeoff/land")
            group, height, yaw, use_current_yaw, duration = TAKEOFF_LAND_2.unpack(body)
            crtp.require_finite((height, yaw, duration), "takeoff/land")
            if not self._in_group(drone, group):
                return 0
            call = swarm.hl_takeoff if command == CMD_TAKEOFF_2 else swarm.hl_land
            return call(drone, height, yaw, use_current_yaw, duration)
        if command in (CMD_TAKEOFF_WITH_VELOCITY, CMD_LAND_WITH_VELOCITY):
            crtp.require_length(body, WITH_VELOCITY.size, what="takeoff/land with velocity")
            group, height, relative, yaw, use_current_yaw, velocity = WITH_VELOCITY.unpack(body)
            crtp.require_finite((height, yaw, velocity), "takeoff/land with velocity")
            if not self._in_group(drone, group):
                return 0
            current_z = float(np.asarray(swarm.est_position)[drone, 2])
            target = current_z + height if relative else height
            if not velocity > 0.0:
                return crtp.EINVAL
            call = swarm.hl_takeoff if command == CMD_TAKEOFF_WITH_VELOCITY else swarm.hl_land
            return call(drone, target, yaw, use_current_yaw, abs(target - current_z) / velocity)
        if command == CMD_STOP:
            crtp.require_length(body, 1, what="stop")
            return swarm.hl_stop(drone) if self._in_group(drone, body[0]) else 0
        if command == CMD_GO_TO:
            crtp.require_length(body, GO_TO_V1.size, what="go-to")
            group, relative, x, y, z, yaw, duration = GO_TO_V1.unpack(body)
            crtp.require_finite((x, y, z, yaw, duration), "go-to")
            if not self._in_group(drone, group):
                return 0
            return swarm.hl_go_to(drone, x, y, z, yaw, duration, bool(relative), False)
        if command == CMD_GO_TO_2:
            crtp.require_length(body, GO_TO_2.size, what="go-to")
            group, relative, linear, x, y, z, yaw, duration = GO_TO_2.unpack(body)
            crtp.require_finite((x, y, z, yaw, duration), "go-to")
            if not self._in_group(drone, group):
                return 0
            return swarm.hl_go_to(drone, x, y, z, yaw, duration, bool(relative), bool(linear))
        if command == CMD_DEFINE_TRAJECTORY:
            crtp.require_length(body, DEFINE_TRAJECTORY.size, what="define trajectory")
            trajectory_id, location, kind, offset, n_pieces = DEFINE_TRAJECTORY.unpack(body)
            if trajectory_id >= NUM_TRAJECTORY_DEFINITIONS:
                return crtp.ENOEXEC
            self.trajectories.descriptions[drone][trajectory_id] = TrajectoryDescription(location, kind, offset, n_pieces)
            return 0
        if command == CMD_START_TRAJECTORY:
            crtp.require_length(body, START_TRAJECTORY_V1.size, what="start trajectory")
            group, relative, reversed_, trajectory_id, timescale = START_TRAJECTORY_V1.unpack(body)
            return self._start_trajectory(drone, group, bool(relative), False, bool(reversed_), trajectory_id, timescale)
        if command == CMD_START_TRAJECTORY_2:
            crtp.require_length(body, START_TRAJECTORY_2.size, what="start trajectory")
            group, relative, relative_yaw, reversed_, trajectory_id, timescale = START_TRAJECTORY_2.unpack(body)
            return self._start_trajectory(drone, group, bool(relative), bool(relative_yaw), bool(reversed_), trajectory_id,
                                          timescale)
        if command == CMD_SPIRAL:
            return crtp.ENOEXEC  # a spiral is a planner segment the sim does not model
        raise crtp.MalformedPacket(f"unknown high-level command {command}")

    def _start_trajectory(self, drone: int, group: int, relative: bool, relative_yaw: bool, reversed_: bool,
                          trajectory_id: int, timescale: float) -> int | None:
        """Fly a defined poly4d trajectory from the trajectory memory; an undefined or compressed one is ignored (0).

        The firmware starts nothing and answers 0 for an id it has no poly4d description of; the
        compressed format is not emulated (ENOEXEC) and a time scale that is not finite and
        positive is refused as EINVAL rather than divided by.
        """
        crtp.require_finite((timescale,), "start trajectory")
        if not self._in_group(drone, group) or trajectory_id >= NUM_TRAJECTORY_DEFINITIONS:
            return 0
        description = self.trajectories.descriptions[drone].get(trajectory_id)
        if description is not None and description.kind != TYPE_POLY4D:
            return crtp.ENOEXEC
        pieces = self.trajectories.poly4d(drone, trajectory_id)
        if pieces is None:
            return 0
        if not timescale > 0.0:
            return crtp.EINVAL
        coefficients, durations = pieces
        if not (np.isfinite(coefficients).all() and np.isfinite(durations).all() and (durations >= 0).all()):
            return crtp.EINVAL
        trajectory = PiecewiseTrajectory(coefficients, durations, 0.0, float(timescale), reversed_)
        return self.swarm.hl_start_trajectory(drone, trajectory, relative, relative_yaw)
