"""`cfswarm fly --sim --fast --viz FILE.rrd` and `cfswarm replay REC --viz FILE.rrd`, end to end through the CLI."""

from __future__ import annotations

import tomllib

import pytest

from cfswarm.viz import paths
from cfswarm.campaign import mission_file
from cfswarm.cli import main
from cfswarm.mission import BUILTIN_DIR
from cfswarm.record import read
from rrd_contents import read_recording

N_AGENTS = 3


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    raw = tomllib.loads((BUILTIN_DIR / "level-monitoring.toml").read_text())
    raw["mission"]["takeoff_hold_s"] = 3.0
    mission = folder / "short.toml"
    mission_file.write(mission, raw)
    status = main(["fly", "--sim", "--fast", "--quiet", "--mission", str(mission), "--duration", "3",
                   "--agent-model", "point_mass", "--record", str(folder / "flight.arrows"),
                   "--viz", str(folder / "flight.rrd")])
    return status, folder


def test_fly_with_viz_file_completes(flight):
    assert flight[0] == 3  # safe and complete; 3 s of flocking cannot reach the curve, so the verdict is missed


def test_fly_writes_a_recording_with_one_sample_per_tick_per_drone(flight):
    folder = flight[1]
    ticks = read(folder / "flight.arrows").num_rows // N_AGENTS
    recording = read_recording(folder / "flight.rrd")
    for entity in (paths.DRONE_ESTIMATE, paths.PLOT_SPEED, paths.PLOT_PSI_ERROR):
        rows = recording[entity].values(next(iter(recording[entity].temporal)))
        assert len(rows) == ticks and all(len(row) == N_AGENTS for row in rows), entity
    assert recording[paths.FIELD_LEVEL_CURVE].static


def test_replay_with_viz_file_gives_the_same_entities(flight):
    folder = flight[1]
    assert main(["replay", str(folder / "flight.arrows"), "--viz", str(folder / "replay.rrd")]) == 0
    assert set(read_recording(folder / "replay.rrd")) == set(read_recording(folder / "flight.rrd"))
