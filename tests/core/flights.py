"""Helpers of the core suite: built-in missions as raw TOML dicts, and short point-mass flights."""

import copy
import tomllib

import sim
from cfswarm.mission import BUILTIN_DIR, parse_mission
from cfswarm.runner import MissionRunner


def builtin_raw(name: str) -> dict:
    return tomllib.loads((BUILTIN_DIR / f"{name}.toml").read_text())


def point_mass(raw: dict, hold_s: float = 3.0) -> dict:
    """The same mission on point masses with a short takeoff hold (tests fly the physics-free model)."""
    raw = copy.deepcopy(raw)
    raw["sim"]["agent_model"] = "point_mass"
    raw["mission"]["takeoff_hold_s"] = hold_s
    return raw


def fly(raw: dict, recorder=None):
    mission = parse_mission(raw, "<test>", "test", None)
    transport = sim.open_sim_transport(mission.sim, mission.starts, None, realtime=False)
    return MissionRunner(mission, transport, recorder, out=None).run()
