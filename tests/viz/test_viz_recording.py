"""A flight logged into a .rrd: what the Rerun SDK reads back from it."""

from __future__ import annotations

import numpy as np
import pytest

from cfswarm.viz import paths
from cfswarm.sim_config import DroneLoss, FaultPlan
from cfswarm.tick_record import Event
from cfswarm.viz.flight_view import RerunViz, VizError
from cfswarm.viz.batch import LINK_RADIUS_M, TRAIL_EVERY_TICKS, TRAIL_SAMPLES
from rrd_contents import read_recording
from synthetic_flight import log_flight, synthetic_ticks, viz_arguments

N_AGENTS = 4
N_TICKS = 120  # not a multiple of the batch size: the last, partial batch must arrive too

SCENE = [paths.WORLD, paths.ARENA_BOX, paths.ARENA_FLOOR, paths.ANCHORS, paths.FIELD_HEATMAP,
         paths.FIELD_LEVEL_CURVE, paths.FIELD_SOURCES]
PER_DRONE_EVERY_TICK = [paths.DRONE_ESTIMATE, paths.DRONE_SHADOW, paths.DRONE_REFERENCE, paths.DRONE_TRUE, paths.DRONE_VELOCITY,
                        paths.GRADIENT_ESTIMATED, paths.GRADIENT_TRUE]
PER_DRONE_PLOTS = [paths.PLOT_SPEED, paths.PLOT_TRACKING_ERROR, paths.PLOT_DISTANCE_TO_SOURCE, paths.PLOT_PSI_ERROR,
                   paths.PLOT_BATTERY, paths.PLOT_LATENCY, paths.PLOT_PACKET_LOSS]
SWARM_PLOTS = [paths.PLOT_MIN_SEPARATION, paths.PLOT_LAMBDA2]


def record(path, ticks, **overrides):
    """Log the ticks into a .rrd at path and read it back."""
    arguments = viz_arguments(N_AGENTS) | overrides
    with RerunViz(str(path), **arguments) as viz:
        log_flight(viz, ticks)
    return read_recording(path)


@pytest.fixture(scope="module")
def flight():
    return list(synthetic_ticks(N_AGENTS, N_TICKS, np.random.default_rng(7)))


@pytest.fixture(scope="module")
def recording(flight, tmp_path_factory):
    return record(tmp_path_factory.mktemp("viz") / "flight.rrd", flight)


def test_recording_holds_the_static_scene(recording):
    for entity in SCENE:
        assert recording[entity].static, entity


def test_anchors_are_labelled_with_their_ids(recording):
    labels = recording[paths.ANCHORS].static["Points3D:labels"]
    assert labels == [f"anchor {i}" for i in range(8)]


def test_every_drone_has_one_sample_per_tick_in_the_scene(recording):
    for entity in PER_DRONE_EVERY_TICK:
        rows = recording[entity].values(next(iter(recording[entity].temporal)))
        assert len(rows) == N_TICKS, entity
        assert all(len(row) == N_AGENTS for row in rows), entity


def test_every_drone_has_one_sample_per_tick_in_each_plot(recording):
    for entity in PER_DRONE_PLOTS:
        rows = recording[entity].values("Scalars:scalars")
        assert len(rows) == N_TICKS and all(len(row) == N_AGENTS for row in rows), entity


def test_swarm_plots_have_one_value_per_tick(recording):
    for entity in SWARM_PLOTS:
        rows = recording[entity].values("Scalars:scalars")
        assert len(rows) == N_TICKS and all(len(row) == 1 for row in rows), entity


def test_samples_sit_at_the_ticks_flight_times(recording, flight):
    expected = np.array([tick.t for tick in flight])
    assert np.allclose(recording[paths.DRONE_ESTIMATE].sorted_times(), expected, atol=1e-9)


def test_estimates_are_the_measured_positions(recording, flight):
    logged = np.array(recording[paths.DRONE_ESTIMATE].values("Points3D:positions"))  # (T, N, 3) float32
    measured = np.array([tick.state.positions for tick in flight])
    assert np.allclose(logged, measured, atol=1e-6)


def test_shadows_sit_on_the_floor_under_the_drones(recording, flight):
    shadows = np.array(recording[paths.DRONE_SHADOW].values("Points3D:positions"))  # (T, N, 3)
    measured = np.array([tick.state.positions for tick in flight])
    assert np.allclose(shadows[..., :2], measured[..., :2], atol=1e-6)
    assert np.all(shadows[..., 2] < 0.01)


def test_each_drone_has_its_own_colour_and_name(recording):
    static = recording[paths.DRONE_ESTIMATE].static
    assert len(set(static["Points3D:colors"])) == N_AGENTS
    assert static["Points3D:labels"] == [f"cf{i}" for i in range(N_AGENTS)]


def test_body_frame_has_three_axes_per_drone(recording):
    rows = recording[paths.DRONE_BODY_FRAME].values("Arrows3D:vectors")
    assert len(rows) == N_TICKS and all(len(row) == 3 * N_AGENTS for row in rows)


def test_trails_are_sampled_every_few_ticks_with_one_strip_per_drone(recording):
    rows = recording[paths.DRONE_TRAILS].values("LineStrips3D:strips")
    assert len(rows) == -(-N_TICKS // TRAIL_EVERY_TICKS)
    assert all(len(row) == N_AGENTS and all(len(strip) == TRAIL_SAMPLES for strip in row) for row in rows)


def test_trail_ends_at_the_drones_current_position(recording, flight):
    last = recording[paths.DRONE_TRAILS].values("LineStrips3D:strips")[-1]
    sampled_tick = flight[(N_TICKS - 1) // TRAIL_EVERY_TICKS * TRAIL_EVERY_TICKS]
    assert np.allclose([strip[-1] for strip in last], sampled_tick.state.positions, atol=1e-6)


def test_links_join_exactly_the_pairs_with_positive_adjacency_as_thick_as_it(recording, flight):
    rows = recording[paths.NEIGHBOUR_LINKS].values("LineStrips3D:strips")
    radii = recording[paths.NEIGHBOUR_LINKS].values("LineStrips3D:radii")
    for tick, strips, widths in zip(flight, rows, radii):
        upper = np.triu(tick.adjacency, 1)
        assert len(strips) == np.count_nonzero(upper > 0)
        assert np.allclose(sorted(widths), sorted(LINK_RADIUS_M * upper[upper > 0]), rtol=1e-5)


def test_events_are_logged_once_each_with_their_levels(recording, flight):
    events = recording[paths.EVENTS]
    texts = events.values("TextLog:text")
    assert texts == [["phase takeoff"], ["cf1: geofence: speed limited"], ["phase flock"]]
    assert events.values("TextLog:level") == [["INFO"], ["WARN"], ["INFO"]]


def test_logged_events_appear_at_their_time(tmp_path, flight):
    with RerunViz(str(tmp_path / "e.rrd"), **viz_arguments(N_AGENTS)) as viz:
        log_flight(viz, flight[:30])
        viz.log_event(Event(0.5, "error", "drone 2 lost its link", agent=2))
    events = read_recording(tmp_path / "e.rrd")[paths.EVENTS]
    texts = events.values("TextLog:text")
    index = texts.index(["cf2: drone 2 lost its link"])
    assert events.values("TextLog:level")[index] == ["ERROR"]
    assert events.sorted_times()[index] == pytest.approx(0.5)


def test_injected_faults_are_announced_at_their_flight_times(tmp_path, flight):
    faults = FaultPlan(setpoint_loss=0.1, lps_outages=((0.4, 0.8),), drone_lost=(DroneLoss(2, 0.6),))
    contents = record(tmp_path / "faults.rrd", flight[:60], faults=faults)
    events = contents[paths.EVENTS]
    announced = dict(zip((row[0] for row in events.values("TextLog:text")), events.sorted_times()))
    assert announced["injected fault: sim.faults.setpoint_loss = 0.1"] == pytest.approx(0.0)
    assert announced["injected fault: LPS outage until 0.8 s"] == pytest.approx(0.4)
    assert announced["injected fault: LPS outage over"] == pytest.approx(0.8)
    assert announced["cf2: injected fault: drone 2 loses its link"] == pytest.approx(0.6)


def test_real_flights_have_no_true_positions(tmp_path, flight):
    ticks = list(synthetic_ticks(N_AGENTS, 30, np.random.default_rng(1)))
    stripped = [type(t)(**{**t.__dict__, "state": type(t.state)(**{**t.state.__dict__, "true_positions": None})})
                for t in ticks]
    contents = record(tmp_path / "real.rrd", stripped, simulated=False)
    assert paths.DRONE_TRUE not in contents


def test_health_plots_stay_empty_without_link_health(tmp_path):
    ticks = list(synthetic_ticks(N_AGENTS, 30, np.random.default_rng(1), with_health=False))
    contents = record(tmp_path / "nohealth.rrd", ticks)
    for entity in (paths.PLOT_BATTERY, paths.PLOT_LATENCY, paths.PLOT_PACKET_LOSS):
        assert contents[entity].rows == 0


def test_source_seeking_without_psi_ref_has_no_level_curve_or_psi_plot(tmp_path, flight):
    contents = record(tmp_path / "seek.rrd", flight[:30], psi_ref=None)
    assert paths.FIELD_LEVEL_CURVE not in contents and paths.PLOT_PSI_ERROR not in contents


def test_the_same_ticks_give_the_same_recorded_data(tmp_path, flight):
    first = record(tmp_path / "a.rrd", flight)
    second = record(tmp_path / "b.rrd", flight)
    assert first.keys() == second.keys()
    for entity in set(first) - {"__properties"}:  # the properties hold the wall-clock start time
        assert first[entity].static == second[entity].static, entity
        for component in first[entity].temporal:
            assert first[entity].values(component) == second[entity].values(component), (entity, component)


def test_target_must_be_live_or_an_rrd_path(tmp_path):
    with pytest.raises(VizError, match="ending in .rrd"):
        RerunViz(str(tmp_path / "flight.mp4"), **viz_arguments(N_AGENTS))


def test_recording_into_a_missing_folder_says_to_create_it(tmp_path):
    with pytest.raises(VizError, match="create it first"):
        RerunViz(str(tmp_path / "nowhere" / "flight.rrd"), **viz_arguments(N_AGENTS))


def test_a_tick_of_a_different_swarm_size_is_refused(tmp_path, flight):
    with RerunViz(str(tmp_path / "n.rrd"), **viz_arguments(N_AGENTS + 1)) as viz:
        with pytest.raises(VizError, match="open a new one"):
            viz.log_tick(flight[0])
