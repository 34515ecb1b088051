"""The control loop's preflight warm-up runs a throwaway copy: the flight that follows is the one without it."""

import numpy as np

from cfswarm.control_loop import ControlLoop
from cfswarm.mission import load_mission
from cfswarm.swarm_state import SwarmState


def test_a_warmed_up_loop_gives_the_references_of_a_fresh_one():
    mission = load_mission("source-seeking")
    resting = np.array(mission.starts, dtype=float)
    preflight = SwarmState(0.0, resting.copy(), np.zeros_like(resting), np.array([True, False, True]))
    preflight.positions[1] = np.nan  # a drone without a state stands in somewhere
    hovering = resting + [0.0, 0.0, mission.takeoff_height_m]
    flight = SwarmState(20.0, hovering, np.zeros_like(hovering), np.ones(3, dtype=bool), mission.field.value(hovering))
    warmed, fresh = ControlLoop(mission), ControlLoop(mission)
    warmed.warm_up(preflight)
    assert warmed.filter.q is None
    for loop in (warmed, fresh):
        loop.start(flight)
    for _ in range(3):
        a, b = warmed.step(flight, None), fresh.step(flight, None)
        for name in ("position", "velocity", "acceleration"):
            assert np.array_equal(getattr(a.verdict.references, name), getattr(b.verdict.references, name))
