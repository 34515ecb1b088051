"""cflib's own behaviours against 10 emulated drones, as its sys_test swarm test rig checks them (written here).

Connection, logging, params, the memory map and the echo round trip of every drone; timing is
measured by scripts/bench_response.py, never asserted here.
"""

from __future__ import annotations

import cflib.crtp
import pytest
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.mem import MemoryElement
from cflib.crazyflie.swarm import CachedCfFactory, Swarm
from cflib.crazyflie.syncLogger import SyncLogger

from cfswarm.cflib_backend.echo import echo_all
from sim.loopback import served

RIG_SIZE = 10


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """Ten served drones and a cflib Swarm connected to all of them."""
    cflib.crtp.init_drivers()
    with served(RIG_SIZE) as server:
        factory = CachedCfFactory(rw_cache=str(tmp_path_factory.mktemp("toc")))
        with Swarm(server.uris, factory=factory) as swarm:
            yield server, swarm


def test_every_drone_logs_a_live_attitude(rig):
    _, swarm = rig
    rolls = {}

    def first_roll(scf):
        config = LogConfig(name="rig", period_in_ms=10)
        config.add_variable("stabilizer.roll", "float")
        with SyncLogger(scf, config) as logger:
            for _timestamp, data, _config in logger:
                rolls[scf.cf.link_uri] = data["stabilizer.roll"]
                break

    swarm.parallel_safe(first_roll)
    assert len(rolls) == RIG_SIZE and all(roll != 0.0 for roll in rolls.values())  # a noisy IMU is never exactly level


def test_every_drone_reports_its_params(rig):
    _, swarm = rig
    values = {}
    swarm.parallel_safe(lambda scf: values.__setitem__(scf.cf.link_uri, scf.cf.param.get_value("stabilizer.estimator")))
    assert set(values.values()) == {"2"}  # the Kalman filter a Loco deck requires


def test_every_drone_has_one_memory_tester(rig):
    _, swarm = rig
    counts = {}
    swarm.parallel_safe(lambda scf: counts.__setitem__(scf.cf.link_uri, len(scf.cf.mem.get_mems(MemoryElement.TYPE_MEMORY_TESTER))))
    assert list(counts.values()) == [1] * RIG_SIZE


def test_every_drone_answers_an_echo_with_its_sequence_number(rig):
    server, swarm = rig
    crazyflies = []
    swarm.parallel_safe(lambda scf: crazyflies.append(scf.cf))
    _, answered = echo_all(crazyflies, 47)
    assert set(answered) == set(server.uris)
