"""The SIL simulator: simulated swarms behind cfswarm's Transport interface.

`open_sim_transport` is the one entry point the CLI uses; each agent model lives in its own
module and is imported only when asked for.
"""

from __future__ import annotations

import importlib

import numpy as np

from cfswarm.sim_config import SimConfig
from cfswarm.transport import Transport
from firmware_params import AnchorLayout

AGENT_MODELS = {
    "point_mass": ("sim.point_mass", "PointMassTransport"),
    "crazyflie": ("sim.crazyflie_transport", "CrazyflieTransport"),
    "unicycle": ("sim.unicycle", "UnicycleTransport"),
    "auv": ("sim.auv", "AuvTransport"),
}


def open_sim_transport(
    config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool
) -> Transport:
    """A simulated swarm of len(starts) agents (starts: (N, 3) resting positions) of config.agent_model."""
    if config.agent_model not in AGENT_MODELS:
        raise ValueError(f"unknown agent_model {config.agent_model!r}; choose one of {', '.join(AGENT_MODELS)}")
    module_name, class_name = AGENT_MODELS[config.agent_model]
    transport_class = getattr(importlib.import_module(module_name), class_name)
    return transport_class(config=config, starts=np.asarray(starts, dtype=float), anchors=anchors, realtime=realtime)
