"""Specification of the Hippocampus AUV (3.13), its cascaded LPV controller (Figure 3.12) and the spiral of Figure 3.16."""

import argparse
from contextlib import contextmanager

import numpy as np
import pytest

import sim
from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import References
from cfswarm.lpv.auv_cache import DEFAULT_AUV_CONTROLLER_FILE, cached_digest, load_cascade
from cfswarm.lpv.auv_design import frozen_closed_loops, inner_plant, outer_plant
from cfswarm.lpv.auv_model import auv_derivative
from cfswarm.lpv.auv_parameters import DEFAULT_AUV_FILE, load_auv_design
from cfswarm.lpv.auv_tracking import AuvTrackingLoop
from cfswarm.lpv.cli import add_parser
from cfswarm.lpv.controller_cache import design_digest
from firmware_params import ConfigError

STEP = 0.001
SPIRAL_RADIUS = 3.0  # m, Figure 3.16
SPIRAL_RISE = 2.0  # m per turn: the thesis does not state the spiral's pitch; a climb of 6 degrees
SPIRAL_SPEEDS = np.array([1.2, 0.6, 0.3])  # m/s, the three speeds of Figure 3.17
SPIRAL_SECONDS = 25.0
SETTLE_SECONDS = 12.0
# A loop of bandwidth omega following a ramp of speed V without feed-forward lags it by V / omega;
# the cascade, with its feed-forward, must stay under 60 % of that at the thesis's outer bandwidth.
BOUNDS_M = 0.6 * SPIRAL_SPEEDS / 1.02
# The spiral's RMS error (m) the cascade flew before station keeping was added to it (measured): above the
# blend's 0.25 m/s the LPV loop acts alone, so it must not get worse by more than round-off.
SPIRAL_RMS_BEFORE_HOLD_M = np.array([0.304, 0.123, 0.056])
# Station keeping: a resting reference is held within this distance (m) once reached. Measured from 30 s to
# 150 s: at most 0.153 m over the five offsets below (seed 3), 0.125 m over eight offsets of up to 5 m in the
# numpy loop; within HOLD_RADIUS_M = 0.1 m of its point an AUV keeps its heading and eases its pitch to level
# (the bearing to the point is noise there), so it wanders slowly about it without circling.
HOLD_BOUND_M = 0.2


@pytest.fixture(scope="module")
def design():
    return load_auv_design()


@pytest.fixture(scope="module")
def cascade():
    return load_cascade()


def integrate(design, states, inputs, seconds):
    """The nonlinear AUV (3.13) from states (N, 12) under held inputs (N, 4), RK4 at STEP; returns the trajectory (K, N, 12)."""
    trajectory = []
    for _ in range(int(round(seconds / STEP))):
        k1 = auv_derivative(states, inputs, design.constants)
        k2 = auv_derivative(states + 0.5 * STEP * k1, inputs, design.constants)
        k3 = auv_derivative(states + 0.5 * STEP * k2, inputs, design.constants)
        k4 = auv_derivative(states + STEP * k3, inputs, design.constants)
        states = states + (STEP / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        trajectory.append(states)
    return np.array(trajectory)


def test_buoyancy_swings_a_rolled_auv_back_through_level_and_its_roll_energy_decays(design):
    states = np.zeros((2, 12))
    states[:, 3] = [0.3, -0.5]  # rad of roll, at rest, thrusters off
    trajectory = integrate(design, states, np.zeros((2, 4)), 10.0)
    roll, roll_rate = trajectory[:, :, 3], trajectory[:, :, 9]
    assert np.all(np.sign(roll).min(axis=0) != np.sign(roll).max(axis=0))  # it crosses level
    c = design.constants
    energy = 0.5 * c.rotational_inertia[0] * roll_rate**2 + c.restoring_moment * (1.0 - np.cos(roll))
    assert np.all(np.diff(energy, axis=0) <= 1e-12)
    assert np.all(energy[-1] < 0.05 * energy[0])
    assert np.all(np.abs(trajectory[:, :, [4, 5]]) < 1e-12)  # a pure roll stays a pure roll


def test_constant_thrust_settles_at_the_speed_where_surge_damping_balances_it(design):
    thrust = np.array([1.0, 2.0, 6.0])  # N
    trajectory = integrate(design, np.zeros((3, 12)), np.column_stack([thrust, np.zeros((3, 3))]), 10.0)
    expected = np.sqrt(thrust / -design.constants.damping_kg_per_m[0])  # f = |X_|u|| u^2
    np.testing.assert_allclose(trajectory[-1, :, 6], expected, rtol=1e-6)
    assert np.all(np.abs(trajectory[-1, :, 7:]) < 1e-12)  # straight ahead, level


def test_the_cached_controller_belongs_to_the_design_file():
    assert cached_digest(DEFAULT_AUV_CONTROLLER_FILE) == design_digest(DEFAULT_AUV_FILE)


def test_inner_controller_stabilises_every_frozen_vertex_and_midpoint(design, cascade):
    inner, _ = cascade
    grid = design.inner.grid
    rhos = np.vstack([grid.points(), 0.5 * (grid.low + grid.high)])
    loops = frozen_closed_loops(lambda rho: inner_plant(design, rho), inner, rhos)
    assert all(loop.is_stable() for loop in loops)
    omega = np.logspace(-3, 4, 400)
    assert max(loop.peak_gain(omega) for loop in loops) <= inner.gamma * 1.01


def test_outer_controller_stabilises_every_frozen_vertex_and_midpoint(design, cascade):
    _, outer = cascade
    grid = design.outer.grid
    middle = 0.5 * (grid.low + grid.high)
    middle[3:] = grid.high[3:]  # at zero sway and heave (3.14) leaves v, w undamped and unactuated: poles at 0
    rhos = np.vstack([grid.points(), middle])
    loops = frozen_closed_loops(lambda rho: outer_plant(design, rho), outer, rhos)
    assert all(loop.is_stable() for loop in loops)
    omega = np.logspace(-4, 3, 400)
    assert max(loop.peak_gain(omega) for loop in loops) <= outer.gamma * 1.01


def spiral(t, speeds):
    """World references (N, 3), velocities and accelerations of the climbing spiral of Figure 3.16 at time t, one per speed."""
    pitch = SPIRAL_RISE / (2.0 * np.pi)
    rate = speeds / np.hypot(SPIRAL_RADIUS, pitch)  # rad/s along the helix
    angle = rate * t
    position = np.column_stack([SPIRAL_RADIUS * np.sin(angle), SPIRAL_RADIUS * (1.0 - np.cos(angle)), pitch * angle])
    velocity = rate[:, None] * np.column_stack([SPIRAL_RADIUS * np.cos(angle), SPIRAL_RADIUS * np.sin(angle), np.full_like(angle, pitch)])
    acceleration = rate[:, None] ** 2 * np.column_stack([-SPIRAL_RADIUS * np.sin(angle), SPIRAL_RADIUS * np.cos(angle), np.zeros_like(angle)])
    return position, velocity, acceleration


def fly_spiral(design, cascade):
    """Three AUVs, one per speed, on the spiral from rest at its start; after SETTLE_SECONDS, tracking errors (K, 3) and pitch (K, 3)."""
    n = SPIRAL_SPEEDS.size
    loop = AuvTrackingLoop(*cascade, design, AuvTrackingLoop.states_at(np.zeros((n, 3)), np.zeros(n)), STEP)
    errors, pitch = [], []
    for k in range(int(round(SPIRAL_SECONDS / STEP))):
        position, velocity, acceleration = spiral(k * STEP, SPIRAL_SPEEDS)
        loop.step(position, np.ones(n, dtype=bool), velocity, acceleration)
        if (k + 1) * STEP > SETTLE_SECONDS:
            errors.append(np.linalg.norm(spiral((k + 1) * STEP, SPIRAL_SPEEDS)[0] - loop.positions(), axis=1))
            pitch.append(loop.states[:, 4].copy())
    return np.array(errors), np.array(pitch)


def test_the_closed_loop_flies_the_spiral_of_figure_3_16_at_three_speeds(design, cascade):
    errors, pitch = fly_spiral(design, cascade)
    rms, worst = np.sqrt(np.mean(errors**2, axis=0)), errors.max(axis=0)
    print(f"spiral tracking error at {SPIRAL_SPEEDS} m/s: RMS {np.round(rms, 3)} m, max {np.round(worst, 3)} m, "
          f"max |pitch| {np.round(np.abs(pitch).max(axis=0), 2)} rad")
    assert np.all(worst < BOUNDS_M)
    assert np.all(rms <= 1.01 * SPIRAL_RMS_BEFORE_HOLD_M)
    assert np.all(np.abs(pitch) < design.inner.grid.high[0])  # no pitch limit cycle: the attitude stays on the inner grid


def test_a_design_file_with_a_bad_weight_names_the_key(tmp_path):
    text = DEFAULT_AUV_FILE.read_text().replace("w_s: {gain: 0.8, zero: 75.0, pole: 0.3}", "w_s: {gain: 0.8, zero: 75.0, pole: -1}")
    path = tmp_path / "auv.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="inner.w_s.pole: must be positive"):
        load_auv_design(path)


def test_a_changed_design_file_no_longer_matches_the_cache(tmp_path):
    path = tmp_path / "auv.yaml"
    path.write_text(DEFAULT_AUV_FILE.read_text().replace("buoyancy_offset_m: 0.01", "buoyancy_offset_m: 0.02"))
    assert cached_digest(DEFAULT_AUV_CONTROLLER_FILE) != design_digest(path)  # load_cascade would rebuild it


@contextmanager
def launched_auvs(seed, starts):
    """AUVs resting at starts (N, 3) behind the transport, launched 1 m up by the commander (1.2 s)."""
    transport = sim.open_sim_transport(SimConfig(agent_model="auv", seed=seed), starts, None, realtime=False)
    with transport:
        transport.connect()
        transport.takeoff(1.0, 1.0)
        for _ in range(12):
            transport.advance(0.1)
        yield transport


def stream_line(seed, seconds):
    """Three AUVs take off, then follow references rising along x at 0.3 m/s; returns (positions, references) at the end."""
    starts = np.array([[1.0, 1.0, 0.0], [1.0, 2.0, 0.0], [1.0, 3.0, 0.0]])
    velocity = np.tile([0.3, 0.0, 0.05], (3, 1))
    with launched_auvs(seed, starts) as transport:
        for k in range(int(round(seconds / 0.1))):
            goal = starts + [0.0, 0.0, 1.0] + velocity * k * 0.1
            transport.send(References(goal, velocity, np.zeros_like(goal)))
            transport.advance(0.1)
        return transport.states().positions, goal + velocity * 0.1


def test_auvs_behind_the_transport_turn_from_random_headings_onto_a_moving_reference():
    positions, references = stream_line(seed=2, seconds=6.0)
    assert np.all(np.linalg.norm(positions - references, axis=1) < 0.15)  # half a second of the reference's travel


def test_the_same_seed_gives_the_same_auv_flight_bit_for_bit():
    assert np.array_equal(stream_line(seed=4, seconds=1.0)[0], stream_line(seed=4, seconds=1.0)[0])


def synthesize_cli(argv):
    parser = argparse.ArgumentParser(prog="cfswarm")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["lpv", "synthesize", "--example", "auv", *argv])
    return args.func(args)


def test_the_auv_example_refuses_the_unicycle_grid_option(capsys):
    assert synthesize_cli(["--grid", "3"]) == 2
    assert "--grid is for unicycle-ct" in capsys.readouterr().err


def test_the_auv_example_names_the_bad_key_of_its_design_file_and_exits_two(tmp_path, capsys):
    path = tmp_path / "auv.yaml"
    path.write_text(DEFAULT_AUV_FILE.read_text().replace("mass_kg: 1.43", "mass_kg: .nan"))
    assert synthesize_cli(["--design", str(path)]) == 2
    assert "vehicle.mass_kg: must be a finite number" in capsys.readouterr().err


def hold(seed, offsets, seconds, step_at=None, step=None):
    """AUVs launched 1 m up, then streamed a resting reference at offsets (N, 3) from where they are (moved by step
    at step_at s if given) at 10 Hz; returns times (K,), distances to the references (K, N) and speeds (K, N)."""
    starts = np.array([[1.0 + 3.0 * k, 1.0, 0.0] for k in range(len(offsets))])
    with launched_auvs(seed, starts) as transport:
        goal = transport.states().true_positions + offsets
        times, distances, speeds = [], [], []
        for k in range(int(round(seconds / 0.1))):
            if step_at is not None and np.isclose(k * 0.1, step_at):
                goal = goal + step
            transport.send(References(goal, np.zeros_like(goal), np.zeros_like(goal)))
            transport.advance(0.1)
            state = transport.states()
            times.append((k + 1) * 0.1)
            distances.append(np.linalg.norm(state.true_positions - goal, axis=1))
            speeds.append(np.linalg.norm(state.velocities, axis=1))
        return np.array(times), np.array(distances), np.array(speeds)


HOLD_OFFSETS = np.array([[0.0, 0.5, 0.0], [0.0, 0.0, 0.5], [-1.0, 0.0, 0.0], [2.0, -2.0, 1.0], [0.1, 0.1, -0.1]])


def test_an_auv_holds_a_resting_reference_for_two_minutes_from_an_offset():
    """Beside, above, behind, far off diagonally and close: each reaches its point and stays on it, never running away."""
    t, distances, speeds = hold(seed=3, offsets=HOLD_OFFSETS, seconds=150.0)
    held = distances[t >= 30.0]
    print(f"holding from {len(HOLD_OFFSETS)} offsets: worst distance after 30 s {np.round(held.max(axis=0), 3)} m, "
          f"worst speed after 30 s {np.round(speeds[t >= 30.0].max(axis=0), 3)} m/s")
    assert np.all(held < HOLD_BOUND_M)
    assert np.all(speeds[t >= 30.0] < 0.2)  # at rest on the point, not circling it


def test_a_step_in_a_resting_reference_is_closed_and_held():
    step = np.array([0.6, -0.4, 0.5])
    t, distances, _ = hold(seed=4, offsets=np.zeros((2, 3)), seconds=90.0, step_at=30.0, step=step)
    assert np.all(distances[(t > 1.0) & (t < 30.0)] < HOLD_BOUND_M)  # held where it was
    assert np.all(distances[np.isclose(t, 30.1)] > 0.8)  # the step
    assert np.all(distances[t >= 60.0] < HOLD_BOUND_M)  # closed within 30 s and held


def test_an_auv_never_exceeds_the_hulls_maximum_speed():
    """A point 12 m away and a reference moving at 3 m/s: the thrust and the commanded speed stop at v_xB max = 1.5 m/s."""
    design = load_auv_design()
    fastest = 0.0
    with launched_auvs(6, np.array([[1.0, 1.0, 0.0], [1.0, 5.0, 0.0]])) as transport:
        velocity = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
        for k in range(300):
            goal = np.array([[13.0, 1.0, 1.0], [1.0 + 3.0 * k * 0.1, 5.0, 1.0]])
            transport.send(References(goal, velocity, np.zeros_like(goal)))
            transport.advance(0.1)
            fastest = max(fastest, np.linalg.norm(transport.states().velocities, axis=1).max())
    print(f"fastest AUV: {fastest:.3f} m/s")
    assert 1.3 < fastest <= design.max_surge_speed_m_s
