"""The one place cfswarm picks a backend: the in-process simulator, cflib's drones, or the emulated servers.

cfswarm imports `sim` only here, and only when a simulated swarm or an emulated device is asked
for, so the ground station runs without the simulator and the two packages never import each
other in a cycle (sim imports only cfswarm's contract: transport, state and config types).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cfswarm.mission import Mission
from cfswarm.sim_config import SimConfig
from cfswarm.transport import Transport
from firmware_params import AnchorLayout


def open_simulated(mission: Mission, realtime: bool) -> Transport:
    """The mission's swarm of [sim] agent_model agents at its start positions, in simulated time (or paced to the wall clock)."""
    import sim

    return sim.open_sim_transport(mission.sim, mission.starts, mission.anchors, realtime=realtime)


def open_drones(uris: Sequence[str], mission: Mission, connect_timeout_s: float) -> Transport:
    """Real (or UDP-emulated) Crazyflies over cflib, one URI per agent in mission order."""
    from cfswarm.cflib_backend.transport import CflibTransport

    return CflibTransport(list(uris), connect_timeout_s=connect_timeout_s, rate_hz=mission.rate_hz)


def record_metadata(mission: Mission, simulated: bool) -> dict[str, str]:
    """What a flight record says about the backend that flew it."""
    if simulated:
        return {"transport": "sim", "agent_model": mission.sim.agent_model}
    return {"transport": "cflib", "agent_model": "crazyflie"}


def serve_drones(argv: Sequence[str], starts: np.ndarray | None, config: SimConfig | None,
                 anchors: AnchorLayout | None) -> int:
    """`cfswarm sim serve`: emulated Crazyflies over UDP for cflib until Ctrl-C; the exit code."""
    from sim import serve

    return serve.main(argv, starts, config, anchors)


def serve_lps_node(node_id: int, mode: int, position: tuple[float, float, float] | None, firmware: str,
                   fault: str | None) -> int:
    """`cfswarm sim lps-node`: one emulated LPS node's USB console until Ctrl-C; the exit code."""
    from sim.lps_node import NodeConfig, NodeConsole, serve_forever

    return serve_forever(NodeConsole(NodeConfig(node_id, mode, position), firmware, fault))
