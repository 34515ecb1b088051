"""Each agent's body in the Rerun scene: its true attitude where the simulator reports one, else the commanded one."""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cfswarm.mission import BUILTIN_DIR
from cfswarm.record import ATTITUDE_COLUMNS, Recorder, metadata, read
from cfswarm.viz import paths
from cfswarm.viz.attitude import BODY_SHAPES, axes_of_quaternions, quaternions_of_axes
from cfswarm.viz.flight_view import RerunViz, VizError, render_record
from rrd_contents import read_recording
from sil_flight import fly, short_mission
from synthetic_flight import log_flight, synthetic_ticks, viz_arguments

N_AGENTS = 3  # the source-seeking mission's swarm, so its record replays
N_TICKS = 60
GRAVITY = 9.81


def with_attitudes(ticks, attitudes: np.ndarray) -> list:
    """The ticks with true attitudes (N, 4) per tick: each tick's state carries attitudes[k % len]."""
    return [dataclasses.replace(tick, state=dataclasses.replace(tick.state, true_attitudes=attitudes[k % len(attitudes)]))
            for k, tick in enumerate(ticks)]


def same_rotations(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether quaternions (..., 4) a and b are the same attitudes (q and -q are one)."""
    return bool(np.allclose(np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1)), 1.0, atol=1e-6))


@pytest.fixture(scope="module")
def attitudes():
    return Rotation.random(N_AGENTS * 4, random_state=5).as_quat().reshape(4, N_AGENTS, 4)


@pytest.fixture(scope="module")
def flight(attitudes):
    return with_attitudes(synthetic_ticks(N_AGENTS, N_TICKS, np.random.default_rng(2)), attitudes)


def record(path, ticks, **overrides):
    with RerunViz(str(path), **(viz_arguments(N_AGENTS) | overrides)) as viz:
        log_flight(viz, ticks)
    return read_recording(path)


@pytest.fixture(scope="module")
def recording(flight, tmp_path_factory):
    return record(tmp_path_factory.mktemp("attitudes") / "flight.rrd", flight)


def test_every_agent_has_one_body_per_tick(recording):
    rows = recording[paths.DRONE_BODY].values("Boxes3D:quaternions")
    assert len(rows) == N_TICKS and all(len(row) == N_AGENTS for row in rows)


def test_the_bodies_turn_with_the_true_attitudes(recording, attitudes):
    rows = recording[paths.DRONE_BODY].values("Boxes3D:quaternions")
    for k, row in enumerate(rows):
        assert same_rotations(row, attitudes[k % len(attitudes)]), f"tick {k}"


def test_the_bodies_stand_at_the_true_positions(recording, flight):
    centres = recording[paths.DRONE_BODY].values("Boxes3D:centers")
    truth = np.array([tick.state.true_positions for tick in flight])
    assert np.allclose(np.array(centres), truth, atol=1e-6)


def test_the_body_frame_arrows_are_the_true_axes(recording, attitudes):
    rows = recording[paths.DRONE_BODY_FRAME].values("Arrows3D:vectors")
    length = BODY_SHAPES["crazyflie"].axis_length_m
    for k, row in enumerate(rows):
        expected = Rotation.from_quat(attitudes[k % len(attitudes)]).as_matrix().transpose(0, 2, 1) * length
        assert np.allclose(np.array(row).reshape(N_AGENTS, 3, 3), expected, atol=1e-6), f"tick {k}"


def test_without_a_true_attitude_a_crazyflie_shows_the_one_its_reference_commands(tmp_path):
    ticks = list(synthetic_ticks(N_AGENTS, 20, np.random.default_rng(4)))  # no attitudes: a real flight's
    rows = record(tmp_path / "commanded.rrd", ticks)[paths.DRONE_BODY].values("Boxes3D:quaternions")
    for tick, row in zip(ticks, rows):
        thrust = tick.references.acceleration + [0.0, 0.0, GRAVITY]
        z_body = Rotation.from_quat(row).apply([0.0, 0.0, 1.0])
        assert np.allclose(z_body, thrust / np.linalg.norm(thrust, axis=1, keepdims=True), atol=1e-6)


def test_an_agent_without_a_true_attitude_falls_back_alone(tmp_path, attitudes):
    partial = attitudes[:1].copy()
    partial[0, 1] = np.nan  # agent 1 reports none
    ticks = with_attitudes(synthetic_ticks(N_AGENTS, 10, np.random.default_rng(6)), partial)
    contents = record(tmp_path / "partial.rrd", ticks)
    rows = contents[paths.DRONE_BODY].values("Boxes3D:quaternions")
    centres = contents[paths.DRONE_BODY].values("Boxes3D:centers")
    for tick, row, centre in zip(ticks, rows, centres):
        assert same_rotations(np.array(row)[[0, 2]], partial[0, [0, 2]])
        thrust = tick.references.acceleration[1] + [0.0, 0.0, GRAVITY]
        assert np.allclose(Rotation.from_quat(row[1]).apply([0.0, 0.0, 1.0]), thrust / np.linalg.norm(thrust), atol=1e-6)
        assert np.allclose(centre[1], tick.state.positions[1]) and np.allclose(centre[0], tick.state.true_positions[0])


def test_an_auv_is_drawn_long_along_its_surge_axis(tmp_path, flight):
    contents = record(tmp_path / "auv.rrd", flight[:10], agent_model="auv")
    half_sizes = np.array(contents[paths.DRONE_BODY].static["Boxes3D:half_sizes"])
    assert half_sizes.shape == (N_AGENTS, 3)
    assert np.all(half_sizes[:, 0] > 2.0 * half_sizes[:, 1]) and np.allclose(half_sizes[:, 1], half_sizes[:, 2])


def test_an_unknown_agent_model_is_refused_naming_it(tmp_path):
    with pytest.raises(VizError, match="'submarine'"):
        RerunViz(str(tmp_path / "x.rrd"), **(viz_arguments(N_AGENTS) | {"agent_model": "submarine"}))


def test_a_replayed_record_shows_the_recorded_attitudes(tmp_path, flight, attitudes):
    path = tmp_path / "flight.arrows"
    recorder = Recorder(path, tomllib.loads((BUILTIN_DIR / "source-seeking.toml").read_text()), seed=2)
    for tick in flight:
        recorder.append(tick)
    recorder.close()
    table = read(path)
    render_record(table, str(tmp_path / "replay.rrd"), metadata(table)["mission"])
    rows = read_recording(tmp_path / "replay.rrd")[paths.DRONE_BODY].values("Boxes3D:quaternions")
    assert len(rows) == N_TICKS
    recorded = np.column_stack([table.column(name).to_numpy() for name in ATTITUDE_COLUMNS]).reshape(N_TICKS, N_AGENTS, 4)
    assert all(same_rotations(row, q) for row, q in zip(rows, recorded))
    assert same_rotations(recorded, np.array([attitudes[k % len(attitudes)] for k in range(N_TICKS)]))


def test_a_simulated_flight_shows_the_attitudes_it_recorded_live_and_replayed(tmp_path):
    mission = short_mission(flock_s=1.0, agent_model="unicycle")
    fly(mission, tmp_path / "flight.arrows", str(tmp_path / "live.rrd"))
    table = read(tmp_path / "flight.arrows")
    recorded = np.column_stack([table.column(name).to_numpy() for name in ATTITUDE_COLUMNS]).reshape(-1, N_AGENTS, 4)
    assert np.isfinite(recorded).all()
    render_record(table, str(tmp_path / "replay.rrd"), metadata(table)["mission"])
    for rrd in ("live.rrd", "replay.rrd"):
        rows = read_recording(tmp_path / rrd)[paths.DRONE_BODY].values("Boxes3D:quaternions")
        assert len(rows) == len(recorded), rrd
        assert all(same_rotations(row, q) for row, q in zip(rows, recorded)), rrd


def test_quaternions_and_axes_convert_both_ways_at_every_attitude_half_turns_included():
    half_turns = Rotation.from_rotvec(np.pi * np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [0.6, 0.8, 0]])).as_quat()
    quaternions = np.concatenate([Rotation.random(500, random_state=1).as_quat(), half_turns])
    axes = axes_of_quaternions(quaternions)
    assert np.allclose(axes, Rotation.from_quat(quaternions).as_matrix().transpose(0, 2, 1), atol=1e-12)
    assert same_rotations(quaternions_of_axes(axes), quaternions)
