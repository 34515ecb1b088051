"""A drone whose LPS estimate puts it under the floor before takeoff is refused at preflight, by name, and nothing flies."""

import numpy as np
import tomllib

from cfswarm.mission import BUILTIN_DIR, load_mission
from cfswarm.safety import SafetySupervisor
from cfswarm.swarm_state import LinkHealth, SwarmState
from faults import fly_in_process


def test_an_estimate_under_the_floor_is_a_preflight_problem_naming_the_drone_and_what_to_check():
    mission = load_mission("source-seeking")
    safety = SafetySupervisor(mission.safety, mission.arena_min, mission.arena_max, mission.min_agents)
    resting = np.array([[3.1, 2.0, 0.02], [1.05, 2.4, -0.27], [2.65, 1.22, -0.24]])  # drone 2 within the slack
    state = SwarmState(0.0, resting, np.zeros((3, 3)), np.ones(3, dtype=bool))
    health = LinkHealth(np.full(3, 4.1), np.ones(3, dtype=bool))
    problems = safety.preflight(state, health, np.ones(3, dtype=bool))
    assert len(problems) == 1, problems
    assert problems[0].startswith("drone 1: estimated at [1.05, 2.4, -0.27], 0.27 m below the floor")
    assert "anchor positions" in problems[0]


def test_the_level_tracking_start_whose_lps_fix_lies_under_the_floor_aborts_before_takeoff(tmp_path):
    """Seed 12's multipath puts the north-west corner drone's estimate 0.3 m under the floor at rest: before, the
    swarm took off (its fix passed at 0.2996 m under) and aborted on its first takeoff tick, at 0.3005, with "left
    the arena"."""
    raw = tomllib.loads((BUILTIN_DIR / "level-tracking.toml").read_text())
    raw["sim"]["seed"] = 12
    flight = fly_in_process(raw, tmp_path / "lt12.arrows")
    assert flight.result.abort_reason.startswith("preflight failed: drone 2: estimated at"), flight.result.abort_reason
    assert "below the floor" in flight.result.abort_reason
    assert not flight.flying_after.any()
    assert np.all(flight.final_true[:, 2] < 0.05)  # never left the floor
