"""Specification of the unicycle agents behind the Transport interface (sim.unicycle)."""

import numpy as np

import sim
from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import References

STARTS = np.array([[1.0, 1.0, 0.0], [3.0, 1.0, 0.0], [2.0, 2.5, 0.0]])


def drive(seed: int, seconds: float = 6.0) -> np.ndarray:
    """Take off, then stream references 1 m east of the starts; returns the (N, 3) positions at the end."""
    transport = sim.open_sim_transport(SimConfig(agent_model="unicycle", seed=seed), STARTS, None, realtime=False)
    with transport:
        transport.connect()
        transport.takeoff(0.5, 1.0)
        for _ in range(20):
            transport.advance(0.1)
        goal = STARTS + [1.0, 0.0, 0.5]
        for _ in range(int(seconds / 0.1)):
            transport.send(References(goal, np.zeros_like(goal), np.zeros_like(goal)))
            transport.advance(0.1)
        return transport.states().positions


def test_unicycles_drive_their_handle_points_to_the_references():
    positions = drive(seed=1, seconds=15.0)
    np.testing.assert_allclose(positions, STARTS + [1.0, 0.0, 0.5], atol=0.02)


def test_same_seed_gives_the_same_flight_bit_for_bit():
    assert np.array_equal(drive(seed=4), drive(seed=4))


def test_a_different_seed_gives_different_initial_headings():
    assert not np.array_equal(drive(seed=4), drive(seed=5))


def test_unicycles_land_and_stop_when_told():
    transport = sim.open_sim_transport(SimConfig(agent_model="unicycle", seed=2), STARTS, None, realtime=False)
    with transport:
        transport.connect()
        transport.takeoff(0.5, 1.0)
        for _ in range(15):
            transport.advance(0.1)
        assert transport.flying().all()
        transport.land(1.0)
        for _ in range(15):
            transport.advance(0.1)
        assert not transport.flying().any()
        np.testing.assert_allclose(transport.states().positions[:, 2], 0.0)
