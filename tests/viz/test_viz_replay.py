"""Replaying a flight record into a .rrd gives the recording the live flight gave."""

from __future__ import annotations

import tomllib

import numpy as np
import pyarrow as pa
import pytest

from cfswarm.viz import paths
from cfswarm.mission import BUILTIN_DIR
from cfswarm.record import Recorder, metadata, read
from cfswarm.viz.flight_view import RerunViz, render_record
from cfswarm.viz.from_record import RecordLayoutError
from rrd_contents import read_recording
from synthetic_flight import log_flight, synthetic_ticks, viz_arguments

N_AGENTS = 3  # the source-seeking mission's swarm
N_TICKS = 80


@pytest.fixture(scope="module")
def mission_raw():
    return tomllib.loads((BUILTIN_DIR / "source-seeking.toml").read_text())


@pytest.fixture(scope="module")
def flight():
    return list(synthetic_ticks(N_AGENTS, N_TICKS, np.random.default_rng(3)))


@pytest.fixture(scope="module")
def table(flight, mission_raw, tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "flight.arrows"
    recorder = Recorder(path, mission_raw, seed=3)
    for tick in flight:
        recorder.append(tick)
    recorder.close()
    return read(path)


@pytest.fixture(scope="module")
def live(flight, tmp_path_factory):
    path = tmp_path_factory.mktemp("live") / "live.rrd"
    with RerunViz(str(path), **(viz_arguments(N_AGENTS) | {"psi_ref": None})) as viz:
        log_flight(viz, flight)
    return read_recording(path)


@pytest.fixture(scope="module")
def replayed(table, tmp_path_factory):
    path = tmp_path_factory.mktemp("replayed") / "replay.rrd"
    render_record(table, str(path), metadata(table)["mission"])
    return read_recording(path)


def test_replay_has_the_entities_of_the_live_recording(live, replayed):
    assert set(replayed) == set(live)


def test_replay_has_one_sample_per_recorded_tick_for_every_drone(replayed):
    for entity in (paths.DRONE_ESTIMATE, paths.DRONE_REFERENCE, paths.DRONE_TRUE, paths.PLOT_SPEED, paths.PLOT_BATTERY):
        rows = replayed[entity].values(next(iter(replayed[entity].temporal)))
        assert len(rows) == N_TICKS and all(len(row) == N_AGENTS for row in rows), entity


def test_replay_shows_the_recorded_positions(live, replayed):
    assert replayed[paths.DRONE_ESTIMATE].values("Points3D:positions") == live[paths.DRONE_ESTIMATE].values("Points3D:positions")


def test_replay_shows_the_recorded_plots(live, replayed):
    for entity in (paths.PLOT_SPEED, paths.PLOT_TRACKING_ERROR, paths.PLOT_DISTANCE_TO_SOURCE, paths.PLOT_LAMBDA2):
        assert np.allclose(replayed[entity].values("Scalars:scalars"), live[entity].values("Scalars:scalars")), entity


def test_replay_recomputes_links_from_the_mission_range_in_the_flock_phase(replayed, table, mission_raw):
    r = mission_raw["flocking"]["r"]
    xy = np.stack([table.column("x").to_numpy(), table.column("y").to_numpy()], axis=-1).reshape(N_TICKS, N_AGENTS, 2)
    gaps = np.linalg.norm(xy[:, :, None] - xy[:, None, :], axis=-1)
    flocking = table.column("phase").to_numpy(zero_copy_only=False).reshape(N_TICKS, N_AGENTS)[:, 0] == "flock"
    within = np.triu(gaps < r, 1).sum(axis=(1, 2)) * flocking
    links = [len(row) for row in replayed[paths.NEIGHBOUR_LINKS].values("LineStrips3D:strips")]
    assert within.sum() > 0
    assert links == within.tolist()


def test_replay_logs_the_recorded_events_as_the_live_flight_did(live, replayed):
    for component in ("TextLog:text", "TextLog:level"):
        assert replayed[paths.EVENTS].values(component) == live[paths.EVENTS].values(component)
    assert replayed[paths.EVENTS].sorted_times().tolist() == live[paths.EVENTS].sorted_times().tolist()


def test_replay_announces_the_recorded_missions_injected_faults(flight, mission_raw, tmp_path):
    faulty = {**mission_raw, "sim": {**mission_raw["sim"], "faults": {"lps_outages": [[0.5, 1.0]]}}}
    recorder = Recorder(tmp_path / "faulty.arrows", faulty, seed=3)
    for tick in flight:
        recorder.append(tick)
    recorder.close()
    table = read(tmp_path / "faulty.arrows")
    render_record(table, str(tmp_path / "faulty.rrd"), metadata(table)["mission"])
    texts = [row[0] for row in read_recording(tmp_path / "faulty.rrd")[paths.EVENTS].values("TextLog:text")]
    assert "injected fault: LPS outage until 1.0 s" in texts and "injected fault: LPS outage over" in texts


def test_a_record_with_a_missing_drone_row_is_refused(table, tmp_path):
    cut = table.slice(1)  # tick 0 loses drone 0
    with pytest.raises(RecordLayoutError, match="every drone"):
        render_record(cut, str(tmp_path / "cut.rrd"), metadata(table)["mission"])


def test_a_record_without_a_required_column_is_refused(table, tmp_path):
    trimmed = table.drop_columns(["ref_x"])
    with pytest.raises(RecordLayoutError, match="ref_x"):
        render_record(trimmed, str(tmp_path / "trim.rrd"), metadata(table)["mission"])


def test_an_empty_record_is_refused(table, tmp_path):
    with pytest.raises(RecordLayoutError, match="no rows"):
        render_record(pa.Table.from_batches([], schema=table.schema), str(tmp_path / "e.rrd"), metadata(table)["mission"])
