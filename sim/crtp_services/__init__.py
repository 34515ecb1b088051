"""The emulated Crazyflie firmware (2026.08, CRTP protocol 12): one service per CRTP port over a simulated swarm.

`EmulatedFirmware` wires the services of N drones to one CrazyflieSwarm: `receive()` answers a
datagram from the ground station, `log_packets()` gives the log data due at the current sim time.
"""

from __future__ import annotations

import numpy as np

from sim.crtp_services.commander import GenericCommanderService, LegacyCommanderService
from sim.crtp_services.console import FLASH_KB, ConsoleService, banner
from sim.crtp_services.high_level_commander import HighLevelCommanderService
from sim.crtp_services.link import LinkService
from sim.crtp_services.localization import LocalizationService
from sim.crtp_services.log import LogService
from sim.crtp_services.mem import MemService
from sim.crtp_services.param import ParamService
from sim.crtp_services.platform import DEVICE_TYPE_NAME, FIRMWARE_VERSION, PlatformService
from sim.crtp_services.router import Router
from sim.crtp_services.supervisor import SupervisorService
from sim.crtp_services.toc import LogToc, ParamToc
from sim.crtp_services.trajectory_memory import TrajectoryMemory

MILLISECONDS = 1000.0


class EmulatedFirmware:
    """The firmware of every drone of a swarm; one instance per fleet, all state indexed by drone."""

    def __init__(self, swarm: object, n_drones: int):
        self.swarm = swarm
        self.n_drones = n_drones
        self.log_toc = LogToc()
        self.param_toc = ParamToc.from_store(swarm.params)
        cpu_ids = [self._give_cpu_id(swarm.params, drone) for drone in range(n_drones)]
        self.console = ConsoleService(
            n_drones, [banner(DEVICE_TYPE_NAME.decode(), FIRMWARE_VERSION.decode(), ids, FLASH_KB) for ids in cpu_ids]
        )
        self.log = LogService(self.log_toc, n_drones)
        self.param = ParamService(self.param_toc, swarm.params)
        trajectories = TrajectoryMemory(n_drones)
        self.mem = MemService(swarm, trajectories)
        services = (
            self.console,
            LinkService(self.console),
            PlatformService(swarm),
            self.log,
            self.param,
            self.mem,
            GenericCommanderService(swarm),
            LegacyCommanderService(swarm),
            HighLevelCommanderService(swarm, n_drones, trajectories),
            LocalizationService(swarm),
            SupervisorService(swarm),
        )
        self.router = Router(services, n_drones)

    def receive(self, drone: int, datagram: bytes) -> list[bytes]:
        """Reply datagrams to one datagram sent to drone `drone`, then the console text waiting for its client."""
        return self.router.route(drone, datagram) + self.console.take(drone)

    @staticmethod
    def _give_cpu_id(params: object, drone: int) -> tuple[int, int, int]:
        """Drone `drone`'s cpu.id0..2: the table's id with the drone's index added to id0, so every drone differs."""
        id0 = (params.get(drone, "cpu.id0") + drone) & 0xFFFFFFFF
        params.set_internal(drone, "cpu.id0", id0)
        return id0, params.get(drone, "cpu.id1"), params.get(drone, "cpu.id2")

    def log_packets(self) -> list[tuple[int, bytes]]:
        """(drone, datagram) log data due at the swarm's current time, for drones whose link is up."""
        now_ms = float(round(float(self.swarm.t) * MILLISECONDS))  # the sim steps in whole milliseconds
        self.console.observe_supervisor(self.swarm.supervisor.state)
        due = self.log.next_due_ms <= now_ms
        if not due.any():
            self.log.now_ms = now_ms
            return []
        firmware_state = {"mem_tester_write_errors": self.mem.write_errors}
        stored = self.log_toc.sample(self.swarm, self.log.variables_due(due), firmware_state)
        return self.log.due_packets(now_ms, stored, np.asarray(self.swarm.link_up, dtype=bool))

    def link_lost(self, drone: int) -> None:
        """The radio link of one drone went down: the firmware resets its log subsystem (log.c logReset)."""
        self.log.reset(drone)

    @property
    def dropped(self) -> np.ndarray:
        """(N,) datagrams each drone dropped as malformed or unexpected."""
        return self.router.dropped
