"""The mission verdict: criteria judged on what the agents truly did, printed, recorded, replayed, and the exit codes."""

import numpy as np
import pytest

from cfswarm.campaign import mission_file
from cfswarm.cli import main
from cfswarm.mission import load_mission, parse_mission
from cfswarm.record import metadata, read
from cfswarm.navigation import LEVEL_MONITORING, LEVEL_TRACKING, SOURCE_SEEKING
from cfswarm.verdict import FlightTrace, default_criteria, judge
from flights import builtin_raw, point_mass


def _trace(positions, dt=0.02, lambda2=1.0, onsets=0):
    """A FlightTrace of positions (T, N, 2) sampled every dt, every agent flying."""
    t = np.arange(positions.shape[0]) * dt
    return FlightTrace(t, positions, np.full(t.size, lambda2), onsets, np.ones(positions.shape[:2], dtype=bool))


def _triangle(centre, side):
    angles = np.array([90.0, 210.0, 330.0]) * np.pi / 180.0
    return np.asarray(centre) + side / np.sqrt(3.0) * np.column_stack([np.cos(angles), np.sin(angles)])


def test_a_triangle_at_rest_around_the_source_meets_every_source_criterion():
    mission = load_mission("source-seeking")
    still = np.repeat(_triangle([2.0, 1.5], 0.6)[None], 600, axis=0)  # 12 s at rest
    verdict = judge(_trace(still), mission.success, mission.kind, mission.field, None, 0.5, True)
    assert verdict.met, verdict.line()
    assert {c.name for c in verdict.criteria} >= {"distance_min_m", "distance_max_m", "centroid_m", "speed_mps",
                                                  "separation_m"}
    assert verdict.line().startswith("verdict: MET")


def test_a_flock_still_drifting_or_parked_away_from_the_source_misses_and_names_the_criterion():
    mission = load_mission("source-seeking")
    steps = np.arange(600)[:, None, None] * 0.02
    drifting = _triangle([1.5, 1.5], 0.6)[None] + steps * np.array([0.1, 0.0])  # 0.1 m/s towards the source
    verdict = judge(_trace(drifting), mission.success, mission.kind, mission.field, None, 0.5, True)
    missed = {c.name for c in verdict.criteria if not c.passed}
    assert not verdict.met and "speed_mps" in missed
    parked = np.repeat(_triangle([1.0, 1.0], 0.6)[None], 600, axis=0)
    verdict = judge(_trace(parked), mission.success, mission.kind, mission.field, None, 0.5, True)
    assert {"centroid_m", "distance_max_m"} <= {c.name for c in verdict.criteria if not c.passed}
    assert "MISSED" in verdict.line()


def test_an_aborted_flight_is_never_met_even_with_every_criterion_passed():
    mission = load_mission("source-seeking")
    still = np.repeat(_triangle([2.0, 1.5], 0.6)[None], 600, axis=0)
    verdict = judge(_trace(still), mission.success, mission.kind, mission.field, None, 0.5, False)
    assert all(c.passed for c in verdict.criteria) and not verdict.met
    assert verdict.line().startswith("verdict: NOT MET")


def _on_ellipse(phase):
    """Points on Psi = 1 of the level-monitoring field (half-axes 1 and 1/sqrt 2 around [2, 1.5])."""
    return np.stack([2.0 + np.cos(phase), 1.5 + np.sin(phase) / np.sqrt(2.0)], axis=-1)


def test_agents_circling_the_level_curve_at_alpha_meet_monitoring_and_the_wrong_way_round_misses():
    mission = load_mission("level-monitoring")
    t = np.arange(0, 32.0, 0.02)
    radius = 0.85  # a mean radius of the ellipse, so the angular rate gives about alpha along it
    rate = mission.law.speed / radius
    phases = rate * t[:, None] + np.array([0.0, 0.5, 1.0])[None]  # (T, 3), counter-clockwise
    forward = judge(_trace(_on_ellipse(phases)), mission.success, mission.kind, mission.field, mission.psi_ref, 0.5, True)
    level = {c.name: c for c in forward.criteria}
    assert level["level_error"].passed and level["level_error"].value < 1e-9
    assert level["curve_speed_mps"].value > 0
    backward = judge(_trace(_on_ellipse(-phases)), mission.success, mission.kind, mission.field, mission.psi_ref, 0.5,
                     True)
    assert not {c.name: c for c in backward.criteria}["curve_speed_mps"].passed
    disconnected = judge(_trace(_on_ellipse(phases), lambda2=0.0, onsets=2), mission.success, mission.kind,
                         mission.field, mission.psi_ref, 0.5, True)
    missed = {c.name for c in disconnected.criteria if not c.passed}
    assert {"connected_fraction", "geofence_interventions"} <= missed


def test_agents_resting_spread_round_the_level_curve_meet_tracking_and_bunched_on_one_side_miss_the_spread():
    field = load_mission("level-monitoring").field
    criteria = default_criteria(LEVEL_TRACKING, 5, 0.9, 1, 1.0, 0.0, 0.25)
    assert criteria.spread_m == pytest.approx(0.675)  # 3/4 d
    spread = np.repeat(_on_ellipse(np.arange(5) * 2 * np.pi / 5)[None], 1600, axis=0)  # 32 s at rest
    verdict = judge(_trace(spread), criteria, LEVEL_TRACKING, field, 1.0, 0.5, True)
    assert verdict.met, verdict.line()
    assert {c.name: c for c in verdict.criteria}["spread_m"].value > 0.8
    bunched = np.repeat(_on_ellipse(np.arange(5) * 0.4)[None], 1600, axis=0)  # on the curve, 0.29-0.37 m apart
    verdict = judge(_trace(bunched), criteria, LEVEL_TRACKING, field, 1.0, 0.5, True)
    assert {c.name for c in verdict.criteria if not c.passed} == {"spread_m"}
    assert "spread_m" in verdict.line() and "MISSED" in verdict.line()


def test_only_level_tracking_judges_the_spread_by_default():
    assert default_criteria(SOURCE_SEEKING, 3, 0.6, 1, None, 0.0, 0.25).spread_m is None
    assert default_criteria(LEVEL_MONITORING, 3, 1.5, 1, 1.0, 0.4, 0.25).spread_m is None


def _mission_file(tmp_path, raw, name="m.toml"):
    return mission_file.write(tmp_path / name, raw)


def _short(raw, seconds):
    raw = point_mass(raw, hold_s=3.0)
    raw["mission"]["duration_s"] = seconds
    return raw


@pytest.mark.parametrize("bound, code", [(1.0, 0), (0.01, 3)], ids=["met-exits-0", "missed-exits-3"])
def test_fly_exits_0_when_the_criteria_are_met_and_3_when_a_safe_flight_misses_them(tmp_path, capsys, bound, code):
    raw = _short(builtin_raw("source-seeking"), 60.0)
    raw["mission"]["success"] = {"distance_min_m": False, "distance_max_m": bound, "centroid_m": 0.3}
    mission = _mission_file(tmp_path, raw)
    record = tmp_path / "flight.arrows"
    assert main(["fly", "--sim", "--fast", "--quiet", "--mission", str(mission), "--record", str(record)]) == code
    out = capsys.readouterr().out
    line = [text for text in out.splitlines() if text.startswith("verdict:")]
    assert line and line[0].startswith("verdict: MET" if code == 0 else "verdict: MISSED")
    recorded = metadata(read(record))
    assert f'"met": {"true" if code == 0 else "false"}' in recorded["verdict"]
    assert main(["replay", str(record)]) == 0
    assert line[0] in capsys.readouterr().out  # replay judges the record again, to the same verdict


def test_the_record_states_the_flocking_values_in_force_as_numbers(tmp_path):
    raw = _short(builtin_raw("source-seeking"), 3.0)
    del raw["flocking"]["r"]
    mission = _mission_file(tmp_path, raw)
    record = tmp_path / "flight.arrows"
    main(["fly", "--sim", "--fast", "--quiet", "--mission", str(mission), "--record", str(record)])
    in_force = metadata(read(record))["in_force"]
    assert in_force["r"] == pytest.approx(1.5 * raw["flocking"]["d"])
    assert in_force["comm_range"] == pytest.approx(5.0)  # the 4 m x 3 m arena's diagonal: every radio reaches
    assert all(isinstance(in_force[key], float) for key in ("comm_range", "d", "c", "mu", "beta", "memory_s"))


def test_success_table_overrides_defaults_and_false_drops_a_criterion():
    raw = builtin_raw("source-seeking")
    raw["mission"]["success"] = {"speed_mps": False, "centroid_m": 0.3}
    mission = parse_mission(raw, "<test>", "test", None)
    assert mission.success.speed_mps is None and mission.success.centroid_m == 0.3


def test_a_flight_with_nothing_to_judge_has_not_met_its_goal():
    mission = load_mission("source-seeking")
    verdict = judge(None, mission.success, mission.kind, mission.field, None, 0.5, True)
    assert not verdict.met and verdict.line().startswith("verdict: MISSED (no flocking phase to judge)")
