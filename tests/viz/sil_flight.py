"""A short simulated mission flown by the real runner on the point-mass swarm, for the visualization tests."""

from __future__ import annotations

import tomllib
from pathlib import Path

from cfswarm.mission import BUILTIN_DIR, Mission, parse_mission
from cfswarm.record import Recorder
from cfswarm.runner import FlightResult, MissionRunner
from cfswarm.viz.flight_view import RerunViz
from cfswarm.viz.from_record import scene_arguments
from sim import open_sim_transport


def short_mission(name: str = "source-seeking", *, flock_s: float = 4.0, agent_model: str = "point_mass") -> Mission:
    """A built-in mission cut to a 3 s takeoff hold and flock_s of flocking, on the given agent model."""
    raw = tomllib.loads((BUILTIN_DIR / f"{name}.toml").read_text())
    raw["mission"].update(duration_s=flock_s, takeoff_hold_s=3.0)
    raw["sim"]["agent_model"] = agent_model
    return parse_mission(raw, f"{name} (shortened for tests)", name, None)


def open_viz(mission: Mission, target: str) -> RerunViz:
    """The visualization for a mission, as `cfswarm fly --viz` opens it."""
    return RerunViz(target, **scene_arguments(mission, simulated=True))


def fly(mission: Mission, record: Path | None, viz_target: str | None) -> FlightResult:
    """Fly the mission as fast as the machine allows, recording and visualizing when asked."""
    transport = open_sim_transport(mission.sim, mission.starts, mission.anchors, realtime=False)
    recorder = Recorder(record, mission.raw, mission.sim.seed) if record is not None else None
    viz = open_viz(mission, viz_target) if viz_target is not None else None
    try:
        return MissionRunner(mission, transport, recorder, viz, out=None).run()
    finally:
        if recorder is not None:
            recorder.close()
        if viz is not None:
            viz.close()
