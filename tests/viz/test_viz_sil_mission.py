"""A real simulated mission (runner + point-mass swarm) recorded with --viz FILE.rrd, and its replay."""

from __future__ import annotations

import numpy as np
import pytest

from cfswarm.viz import paths
from cfswarm.record import metadata, read
from cfswarm.viz.flight_view import render_record
from rrd_contents import read_recording
from sil_flight import fly, short_mission

SCENE = [paths.ARENA_BOX, paths.ARENA_FLOOR, paths.ANCHORS, paths.FIELD_HEATMAP, paths.FIELD_SOURCES]
PER_TICK = [paths.DRONE_ESTIMATE, paths.DRONE_REFERENCE, paths.DRONE_TRUE, paths.DRONE_VELOCITY, paths.DRONE_BODY_FRAME,
            paths.GRADIENT_ESTIMATED, paths.GRADIENT_TRUE, paths.NEIGHBOUR_LINKS, paths.PLOT_SPEED,
            paths.PLOT_TRACKING_ERROR, paths.PLOT_DISTANCE_TO_SOURCE, paths.PLOT_MIN_SEPARATION, paths.PLOT_LAMBDA2]


@pytest.fixture(scope="module")
def mission():
    return short_mission()


@pytest.fixture(scope="module")
def flown(mission, tmp_path_factory):
    folder = tmp_path_factory.mktemp("sil")
    result = fly(mission, folder / "flight.arrows", str(folder / "flight.rrd"))
    return result, read(folder / "flight.arrows"), read_recording(folder / "flight.rrd"), folder


def test_the_mission_flies_to_completion_with_the_viz_attached(flown):
    result = flown[0]
    assert result.completed, result.abort_reason


def test_the_recording_holds_the_scene_of_the_mission(flown):
    recording = flown[2]
    for entity in SCENE:
        assert recording[entity].static, entity


def test_every_recorded_tick_has_one_sample_per_drone(flown, mission):
    table, recording = flown[1], flown[2]
    ticks = table.num_rows // mission.n_agents
    for entity in PER_TICK:
        assert recording[entity].rows == ticks, entity
    for entity in (paths.DRONE_ESTIMATE, paths.PLOT_SPEED):
        rows = recording[entity].values(next(iter(recording[entity].temporal)))
        assert all(len(row) == mission.n_agents for row in rows), entity


def test_link_health_is_plotted_for_every_tick_that_reported_it(flown, mission):
    table, recording = flown[1], flown[2]
    reported = np.isfinite(table.column("vbat").to_numpy()).reshape(-1, mission.n_agents).any(axis=1).sum()
    assert reported > 0
    for entity in (paths.PLOT_BATTERY, paths.PLOT_LATENCY, paths.PLOT_PACKET_LOSS):
        assert recording[entity].rows == reported, entity


def test_every_phase_of_the_mission_is_in_the_event_log(flown):
    texts = {line for row in flown[2][paths.EVENTS].values("TextLog:text") for line in row}
    assert {f"phase {p}" for p in ("connect", "takeoff", "flock", "land", "done")} <= texts


@pytest.fixture(scope="module")
def replayed(flown):
    table, folder = flown[1], flown[3]
    render_record(table, str(folder / "replay.rrd"), metadata(table)["mission"])
    return read_recording(folder / "replay.rrd")


def test_replaying_the_record_gives_the_same_entities_and_samples(flown, replayed):
    recording = flown[2]
    assert set(replayed) == set(recording)
    for entity in recording:
        assert replayed[entity].rows == recording[entity].rows, entity


def test_replay_shows_what_the_live_flight_showed(flown, replayed):
    recording = flown[2]
    for entity, component in ((paths.DRONE_ESTIMATE, "Points3D:positions"), (paths.DRONE_TRUE, "Points3D:positions"),
                              (paths.PLOT_SPEED, "Scalars:scalars"), (paths.EVENTS, "TextLog:level")):
        assert replayed[entity].values(component) == recording[entity].values(component), entity


def test_replay_recomputes_the_live_neighbour_links(flown, replayed):
    live = flown[2][paths.NEIGHBOUR_LINKS].values("LineStrips3D:radii")
    again = replayed[paths.NEIGHBOUR_LINKS].values("LineStrips3D:radii")
    assert any(len(row) for row in live)
    assert len(live) == len(again)
    for live_row, replay_row in zip(live, again):
        assert len(live_row) == len(replay_row)
        assert np.allclose(sorted(live_row), sorted(replay_row), atol=1e-6)
