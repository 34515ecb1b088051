"""The coupled controller scheduled on v_t: the modal plant's frame decides whether the travelled distance meets v_t.

Its near-integrating states hold the virtual reference p, so they carry how far the formation has
moved since they were zero. On the thesis's modal plant (ABSOLUTE: (3.11) turns the agent's
absolute position) the vertex controllers compensate a turn of that distance, which the network,
measuring only differences of positions, does not have; on the TRACKING plant they do not.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfswarm.formation.flight import fly_formation
from cfswarm.formation.leader_path import LeaderPath
from cfswarm.formation.mission_file import load_formation_mission
from cfswarm.lpv.formation_cache import load_coupled
from cfswarm.lpv.formation_design import ABSOLUTE, TRACKING, coupled_modal_plant, load_formation_design


def torque_per_metre_held(rotation: str, v_t: float) -> float:
    """|tau| the controller at v_t gives from the state that holds 1 m of p at v_t = 0 with no error (N m per m)."""
    controller = load_coupled(load_formation_design(), rotation=rotation).controller
    rest = controller.frozen(0.0)
    n = rest.A.shape[0]
    held, *_ = np.linalg.lstsq(np.vstack([np.eye(n) - rest.A, rest.C[:2]]), np.r_[np.zeros(n), 1.0, 0.0], rcond=None)
    return float(abs((controller.frozen(v_t).C @ held)[3]))


def test_on_the_thesis_plant_a_held_reference_turns_into_torque_when_v_t_moves():
    assert torque_per_metre_held(ABSOLUTE, 0.1) > 0.1


def test_on_the_tracking_plant_a_held_reference_gives_almost_no_torque_at_any_v_t():
    assert torque_per_metre_held(TRACKING, 0.1) < 0.01 * torque_per_metre_held(ABSOLUTE, 0.1)
    assert torque_per_metre_held(TRACKING, 1.0) < 0.01


def test_the_tracking_plant_differs_from_the_thesis_plant_only_where_v_t_meets_the_reference():
    design = load_formation_design()
    at_rest = [coupled_modal_plant(design, 0.0, 1.5, rotation).A for rotation in (ABSOLUTE, TRACKING)]
    turning = [coupled_modal_plant(design, 0.5, 1.5, rotation).A for rotation in (ABSOLUTE, TRACKING)]
    assert np.array_equal(*at_rest)
    changed = np.argwhere(turning[0] != turning[1])
    assert changed.size and set(changed[:, 0]) <= {0, 1} and set(changed[:, 1]) <= {4, 5}  # agent position <- J's state


def test_an_unknown_rotation_is_refused():
    with pytest.raises(ValueError, match="unknown rotation"):
        coupled_modal_plant(load_formation_design(), 0.0, 1.5, "sideways")


def test_the_scheduled_coupled_network_stays_bounded_on_a_long_fast_drive():
    """The thesis-plant controller scheduled on v_t diverged after about 10 m; this drive is 30 m, no obstacles."""
    mission = load_formation_mission("formation-leader-follower").with_overrides(duration_s=190.0)
    mission = replace(mission, path=LeaderPath(np.array([[0.0, 0.0], [30.0, 0.0]]), 0.2, 30.0),
                      obstacles=replace(mission.obstacles, centers=mission.obstacles.centers + 1000.0))
    trace = fly_formation(mission)
    error = np.linalg.norm(trace.formation_error.reshape(trace.t.size, -1), axis=1)
    assert np.all(np.isfinite(error)) and error.max() < 2.0
    assert np.abs(trace.position[-1, mission.leader, 0] - 30.0) < 0.1  # the drive was flown to its end
