"""The formation study's outcomes over seeds (seeds vary the starts and headings), and its records replayed and checked."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from cfswarm.cli import main
from cfswarm.formation.flight import fly_formation
from cfswarm.formation.mission_file import load_formation_mission
from cfswarm.formation.network import COUPLED, SEPARATED
from cfswarm.formation.verdict import judge

SHORT = Path(__file__).resolve().parent / "short-formation.toml"


@pytest.fixture(scope="module", params=[1, 2], ids=["seed1", "seed2"])
def outcomes(request):
    """Both designs flown on the short scene from the same starts."""
    base = load_formation_mission(SHORT).with_overrides(seed=request.param)
    return {design: judge(fly_formation(base.with_overrides(design=design)), base.success, base.offsets)
            for design in (COUPLED, SEPARATED)}


def test_no_follower_touches_an_obstacle_or_another_follower(outcomes):
    for design, outcome in outcomes.items():
        assert outcome.min_clearance > 0.1, design
        assert outcome.min_separation > 0.2, design
        assert outcome.avoiding_s > 30.0, design  # the scene does make them avoid


def test_the_coupled_design_keeps_the_lower_formation_error_while_avoiding(outcomes):
    assert outcomes[COUPLED].avoiding_mean < 0.8 * outcomes[SEPARATED].avoiding_mean
    assert outcomes[COUPLED].avoiding_peak < outcomes[SEPARATED].avoiding_peak


def test_both_designs_meet_the_short_missions_criteria(outcomes):
    for design, outcome in outcomes.items():
        assert outcome.met, f"{design}: {outcome.line()}"


def test_the_followers_form_up_from_scattered_starts_before_the_leader_moves():
    mission = load_formation_mission(SHORT)
    trace = fly_formation(replace(mission, duration_s=mission.path.hold_s))
    initial, formed = (float((trace.formation_error[k] ** 2).sum() ** 0.5) for k in (0, -1))
    assert initial > 0.5 and formed < 0.05


def test_a_flown_record_replays_and_checks_bit_for_bit(tmp_path, capsys):
    record = tmp_path / "short.arrows"
    assert main(["fly", "--sim", "--fast", "--mission", str(SHORT), "--duration", "25", "--record", str(record)]) == 0
    assert "verdict: met" in capsys.readouterr().out
    assert main(["replay", str(record), "--check"]) == 0
    assert "every column identical bit for bit" in capsys.readouterr().out


def test_replay_check_fails_on_a_record_of_another_seed(tmp_path, capsys):
    """A check must be able to fail: the rows of seed 1 under the metadata of seed 2 differ from seed 2's flight."""
    from cfswarm.formation.record import FLOAT_COLUMNS, FORMATION_SCHEMA, FormationRecorder, sample_arrays
    from cfswarm.record import read_checked

    record = tmp_path / "seed1.arrows"
    assert main(["fly", "--sim", "--fast", "--mission", str(SHORT), "--duration", "5", "--record", str(record)]) == 0
    mission = load_formation_mission(SHORT).with_overrides(seed=2, duration_s=5.0)
    cols = sample_arrays(read_checked(record, FORMATION_SCHEMA)[0], mission.n_agents)
    forged = tmp_path / "forged.arrows"
    recorder = FormationRecorder(forged, mission.raw, mission.seed)
    for k in range(cols["t"].shape[0]):
        recorder.append(float(cols["t"][k, 0]), str(cols["phase"][k, 0]),
                        {name: cols[name][k].astype(float) for name in FLOAT_COLUMNS})
    recorder.close("completed")
    capsys.readouterr()
    assert main(["replay", str(forged), "--check"]) == 1
    assert "check FAILED at sample 0" in capsys.readouterr().err


def test_compare_prints_the_table_and_writes_the_figure(tmp_path, capsys):
    png = tmp_path / "error.png"
    assert main(["formation", "compare", "--mission", str(SHORT), "--duration", "60", "--png", str(png),
                 "--records", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "||e||_2 mean while avoiding (m)" in out and "coupled" in out and "separated" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(path.name for path in tmp_path.glob("*.arrows")) == [
        "short-formation-coupled-seed1.arrows", "short-formation-separated-seed1.arrows"]


def test_a_flight_and_its_record_render_in_rerun(tmp_path, capsys):
    live, replayed, record = tmp_path / "live.rrd", tmp_path / "replayed.rrd", tmp_path / "r.arrows"
    assert main(["fly", "--sim", "--fast", "--mission", str(SHORT), "--duration", "3", "--record", str(record),
                 "--viz", str(live)]) == 0
    assert main(["replay", str(record), "--viz", str(replayed)]) == 0
    assert live.stat().st_size > 1000 and replayed.stat().st_size > 1000


def test_sigterm_ends_a_formation_flight_with_a_whole_record_that_says_so(tmp_path):
    import signal
    import subprocess
    import sys

    from cfswarm.formation.record import FORMATION_SCHEMA
    from cfswarm.record import read_checked

    record = tmp_path / "stopped.arrows"
    flight = subprocess.Popen([sys.executable, "-m", "cfswarm.cli", "fly", "--sim", "--mission", str(SHORT),
                               "--record", str(record)], stderr=subprocess.PIPE, text=True)
    try:
        lines = iter(flight.stderr.readline, "")  # warnings may come first; the flight says when it starts
        assert any(line.startswith("flying short-formation") for line in lines)  # real time: it flies for 150 s
        flight.send_signal(signal.SIGTERM)
        assert flight.wait(timeout=60) == 143
    finally:
        flight.kill()
        flight.stderr.close()
    _, integrity = read_checked(record, FORMATION_SCHEMA)
    assert integrity.status == "verified" and "aborted: SIGTERM" in integrity.detail


def test_the_coupled_network_flies_the_same_formation_wherever_the_scene_lies():
    """Its references leave the body frame as increments: nothing depends on where the world origin is."""
    import numpy as np

    from cfswarm.formation.leader_path import LeaderPath

    mission = load_formation_mission(SHORT).with_overrides(duration_s=40.0)
    shift = np.array([50.0, -30.0])
    moved = replace(mission, path=LeaderPath(mission.path.waypoints + shift, mission.path.speed, mission.path.hold_s),
                    obstacles=replace(mission.obstacles, centers=mission.obstacles.centers + shift))
    here, there = fly_formation(mission), fly_formation(moved)
    assert np.max(np.abs(here.formation_error - there.formation_error)) < 1e-9
    assert np.max(np.abs(here.position + shift - there.position)) < 1e-9
