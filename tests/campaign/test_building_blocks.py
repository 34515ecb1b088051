"""The pieces under a campaign: sweep expansion, the Wilson interval, the flight margin, the mission writer."""

import math
import tomllib

import numpy as np
import pytest

from cfswarm.campaign import mission_file
from cfswarm.campaign.flight import margin, warm_up_task
from cfswarm.campaign.spec import load_campaign
from cfswarm.campaign.summary import wilson
from cfswarm.campaign.sweep import combinations
from cfswarm.campaign.tune import trial_score
from cfswarm.mission import BUILTIN_DIR, builtin_missions, load_mission, parse_mission
from cfswarm.verdict import Criterion
from campaigns import SHORT, campaign_file


def test_grid_runs_the_last_axis_fastest_and_zip_pairs_values():
    axes = {"flocking.c": [0.5, 1.0], "sim.faults.setpoint_loss": [0.0, 0.1, 0.2]}
    grid = combinations(axes, "grid")
    assert len(grid) == 6 and grid[1] == (("flocking.c", 0.5), ("sim.faults.setpoint_loss", 0.1))
    zipped = combinations({"flocking.c": [0.5, 1.0], "flocking.mu": [0.1, 0.2]}, "zip")
    assert zipped == [(("flocking.c", 0.5), ("flocking.mu", 0.1)), (("flocking.c", 1.0), ("flocking.mu", 0.2))]
    assert combinations({}, "grid") == combinations({}, "zip") == [()]


def test_a_seed_range_and_nested_keys_reach_the_flown_mission(tmp_path):
    spec = load_campaign(campaign_file(tmp_path, 'seeds = { start = 7, count = 3 }\n[campaign.set]\n'
                                                 '"sim.faults.setpoint_loss" = 0.1\n[campaign.sweep]\n'
                                                 '"field.noise_snr_db" = [20.0, 30.0]\n'))
    tasks = spec.tasks()
    assert [t.flight for t in tasks] == list(range(6)) and [t.seed for t in tasks[:3]] == [7, 8, 9]
    mission = tasks[4].mission()
    assert mission.sim.seed == 8 and mission.sim.faults.setpoint_loss == 0.1
    assert mission.raw["field"]["noise_snr_db"] == 30.0
    assert "faults" not in load_mission(SHORT).raw["sim"]  # the base mission is left as it was


def test_wilson_interval_matches_the_textbook_values():
    low, high = wilson(np.array([0, 5, 10]), np.array([4, 10, 10]))
    np.testing.assert_allclose(low, [0.0, 0.236593, 0.722467], atol=1e-6)
    np.testing.assert_allclose(high, [0.489891, 0.763407, 1.0], atol=1e-6)
    assert wilson(0, 100)[0] == 0.0 and wilson(100, 100)[1] == 1.0  # exact, so error bars never go negative


def test_margin_is_the_worst_relative_slack_and_nan_when_unmeasured():
    criteria = (Criterion("speed_mps", 0.1, None, 0.05), Criterion("separation_m", 0.5, 0.25, None))
    assert margin(criteria) == pytest.approx(-1.0)
    assert math.isnan(margin(())) and math.isnan(margin((Criterion("x", math.nan, None, 1.0),)))
    sources = Criterion("sources", 1.0, 1.0, None)  # met exactly: no slack to rank by, left out
    assert margin((sources, Criterion("centroid_m", 0.05, None, 0.1))) == pytest.approx(0.5)
    assert margin((Criterion("sources", 0.0, 1.0, None), Criterion("centroid_m", 0.05, None, 0.1))) == -1.0
    assert margin((sources,)) == 0.0


def test_one_more_success_outweighs_any_margin():
    rows = lambda met, m: [{"met": x, "margin": m} for x in met]  # noqa: E731
    assert trial_score(rows([True, False], -9.0)).score > trial_score(rows([False, False], 9.0)).score
    assert trial_score(rows([False, False], 0.2)).score > trial_score(rows([False, False], -0.2)).score
    assert trial_score(rows([False], math.nan)).score == trial_score(rows([False], -10.0)).score


@pytest.mark.parametrize("name", builtin_missions())
def test_every_builtin_mission_survives_the_mission_writer(name, tmp_path):
    raw = tomllib.loads((BUILTIN_DIR / f"{name}.toml").read_text())
    path = mission_file.write(tmp_path / f"{name}.toml", raw, f"{name}, written back")
    assert tomllib.loads(path.read_text()) == raw
    assert path.read_text().startswith(f"# {name}, written back\n")
    parse_mission(tomllib.loads(path.read_text()), str(path), name, BUILTIN_DIR)


@pytest.mark.parametrize("name", builtin_missions())
def test_every_builtin_mission_s_warm_up_flight_is_a_valid_mission(name, tmp_path):
    """Each worker's warm-up flies the campaign's mission for 2 s: Mission II's lattice switch (hold 2 s) was refused
    in so short a flight, and every worker of its campaign failed to start."""
    path = tmp_path / "warm.toml"
    path.write_text(f'[campaign]\nmission = "{name}"\nseeds = [1]\n')
    spec = load_campaign(path)
    short = warm_up_task(spec.tasks()[0]).mission()
    assert short.duration_s == 2.0
