"""Each simulated transport reports its agents' true attitudes: unit quaternions (x, y, z, w), body to the z-up world."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import sim
from cfswarm.lpv.auv_tracking import AuvTrackingLoop
from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import References
from firmware_params import load_anchors, load_param_file

STARTS = np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [1.5, 2.0, 0.0]])
EAST_X, EAST_Y, EAST_Z = np.eye(3)


def body_axis(quaternions: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """(N, 3) a body axis of each attitude (N, 4) in world coordinates."""
    return Rotation.from_quat(quaternions).apply(axis)


def transport(agent_model: str, **config):
    opened = sim.open_sim_transport(SimConfig(agent_model=agent_model, seed=3, **config), STARTS, None, realtime=False)
    opened.connect()
    return opened


@pytest.fixture
def crazyflies():
    swarm = transport("crazyflie", lps_noise=False, imu_noise=False)
    swarm.configure(load_param_file(), load_anchors())
    swarm.takeoff(0.5, 2.0)
    for _ in range(200):
        swarm.advance(0.02)
    yield swarm
    swarm.close()


def test_a_hovering_crazyflie_is_level_and_faces_x(crazyflies):
    attitudes = crazyflies.states().true_attitudes
    assert attitudes.shape == (3, 4) and np.allclose(np.linalg.norm(attitudes, axis=1), 1.0)
    assert np.all(body_axis(attitudes, EAST_Z)[:, 2] > np.cos(np.radians(1.0)))
    assert np.all(body_axis(attitudes, EAST_X)[:, 0] > np.cos(np.radians(2.0)))  # takeoff keeps yaw 0


def test_a_crazyflie_pushed_along_x_tilts_its_thrust_axis_towards_it(crazyflies):
    here = crazyflies.states().true_positions
    goal = here + [0.5, 0.0, 0.0]
    crazyflies.send(References(goal, np.zeros_like(goal), np.tile([3.0, 0.0, 0.0], (3, 1))))
    crazyflies.advance(0.1)
    attitudes = crazyflies.states().true_attitudes
    assert np.all(body_axis(attitudes, EAST_Z)[:, 0] > np.sin(np.radians(5.0)))


def auvs_at(phi: float, theta: float, psi: float, surge_m_s: float = 0.0):
    """Three AUVs placed at the starts with NED Euler angles (phi, theta, psi) and a surge speed."""
    auvs = transport("auv")
    states = AuvTrackingLoop.states_at(STARTS + [0.0, 0.0, 1.0], np.full(3, psi))
    states[:, 3], states[:, 4], states[:, 6] = phi, theta, surge_m_s
    auvs.tracking.states[:] = states
    return auvs


def test_a_level_auv_heading_north_east_points_its_surge_axis_there_in_the_world_frame():
    attitudes = auvs_at(0.0, 0.0, np.pi / 4).states().true_attitudes
    north_east = np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0)  # NED (1, 1, 0): the world is NED turned about x
    assert np.allclose(body_axis(attitudes, EAST_X), north_east)
    assert np.allclose(body_axis(attitudes, EAST_Z), EAST_Z)  # level: its up is the world's


def test_a_pitched_auv_points_its_surge_axis_along_its_velocity_nose_up():
    auvs = auvs_at(0.0, 0.3, -2.0, surge_m_s=0.5)
    attitudes = auvs.states().true_attitudes
    velocity = auvs.tracking.velocities()  # the model's own body-to-NED rotation, turned to the world
    assert np.allclose(body_axis(attitudes, EAST_X), velocity / np.linalg.norm(velocity, axis=1, keepdims=True))
    assert np.allclose(body_axis(attitudes, EAST_X)[:, 2], np.sin(0.3))  # positive NED pitch climbs


def test_a_rolled_auv_lifts_its_left_side():
    attitudes = auvs_at(0.3, 0.0, 0.0).states().true_attitudes  # NED roll: starboard down
    assert np.allclose(body_axis(attitudes, EAST_Y), [0.0, np.cos(0.3), np.sin(0.3)])


def test_a_unicycle_faces_from_its_centre_towards_its_handle_point():
    unicycles = transport("unicycle")
    state = unicycles.states()
    attitudes = state.true_attitudes
    assert np.array_equal(attitudes[:, :2], np.zeros((3, 2)))  # planar: a turn about z only
    ahead = state.true_positions[:, :2] - unicycles.tracking.states[:, :2]
    assert np.allclose(body_axis(attitudes, EAST_X)[:, :2], ahead / np.linalg.norm(ahead, axis=1, keepdims=True))


def test_a_point_mass_has_no_attitude():
    assert np.isnan(transport("point_mass").states().true_attitudes).all()
