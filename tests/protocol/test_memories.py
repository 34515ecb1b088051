"""The memories of an emulated Crazyflie 2.1 with a Loco deck, through cflib's memory API over UDP."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from cflib.crazyflie.mem import MemoryElement
from cflib.crazyflie.mem.trajectory_memory import Poly4D

from cflib_harness import wait_flight, wait_until
from sim.crtp_services.mem import MEM_TYPE_DECK_MEM
from sim.loopback import served
from test_hl_reconnect import HeightLog, connect

FIRMWARE_ORDER = [MemoryElement.TYPE_I2C, MemoryElement.TYPE_TRAJ, MemoryElement.TYPE_MEMORY_TESTER,
                  MemoryElement.TYPE_1W, MEM_TYPE_DECK_MEM, MemoryElement.TYPE_LOCO2]
LOCO_DECK = (0xBC, 0x06)


@pytest.fixture(scope="module")
def drone(tmp_path_factory):
    """One served drone and one cflib connection to it, shared by the memory tests."""
    with served(1) as server:
        with connect(server.uris[0], str(tmp_path_factory.mktemp("toc"))) as scf:
            yield server, scf


def test_the_memory_map_lists_the_firmware_memories_in_registration_order(drone):
    _, scf = drone
    assert [memory.type for memory in scf.cf.mem.mems] == FIRMWARE_ORDER
    assert [memory.id for memory in scf.cf.mem.mems] == list(range(len(FIRMWARE_ORDER)))
    assert len(scf.cf.mem.get_mems(MemoryElement.TYPE_MEMORY_TESTER)) == 1


def test_the_eeprom_holds_a_valid_config_block(drone):
    _, scf = drone
    [eeprom] = scf.cf.mem.get_mems(MemoryElement.TYPE_I2C)
    done = threading.Event()
    eeprom.update(lambda _memory: done.set())
    assert done.wait(5.0)
    assert eeprom.valid  # the checksum matched
    assert eeprom.elements == {"version": 1, "radio_channel": 80, "radio_speed": 2, "pitch_trim": 0.0, "roll_trim": 0.0,
                               "radio_address": 0xE7E7E7E7E7}


def test_the_memory_tester_reads_its_address_pattern_and_checks_writes(drone):
    server, scf = drone
    [tester] = scf.cf.mem.get_mems(MemoryElement.TYPE_MEMORY_TESTER)
    read = threading.Event()
    tester.read_data(5, 1000, lambda _memory: read.set())
    assert read.wait(5.0) and tester.readValidationSuccess
    written = threading.Event()
    tester.write_data(5, 1000, lambda _memory, _address: written.set())
    assert written.wait(5.0)
    emulated = server.firmware.mem.memories[tester.id]
    assert emulated.write_errors == [0]
    scf.cf.mem.write(tester, 7, [0, 0], flush_queue=True)  # bytes 7 and 8 should read 7 and 8
    assert wait_until(lambda: emulated.write_errors == [1], 5.0)


def test_the_loco_deck_is_found_through_its_one_wire_memory(drone):
    _, scf = drone
    deck = scf.cf.mem.ow_search(vid=LOCO_DECK[0], pid=LOCO_DECK[1])
    assert deck.valid and deck.elements["Board name"] == "bcLoco"


def test_the_deck_memory_answers_the_query_with_no_deck_firmware_areas(drone):
    _, scf = drone
    [manager] = scf.cf.mem.get_mems(MEM_TYPE_DECK_MEM)
    answered = threading.Event()
    found = {}
    manager.query_decks(lambda memories: (found.update(memories), answered.set()))
    assert answered.wait(5.0)
    assert found == {}  # the Loco deck driver defines no deck memory area


def test_the_loco2_memory_lists_the_installed_anchors(drone):
    server, scf = drone
    [loco] = scf.cf.mem.get_mems(MemoryElement.TYPE_LOCO2)
    done = threading.Event()
    loco.update_id_list(lambda _memory: done.set())
    assert done.wait(5.0)
    assert sorted(loco.anchor_ids) == sorted(int(i) for i in server.swarm.anchors.ids)


def smooth_piece(duration: float, dx: float) -> Poly4D:
    """One poly4d piece moving dx along x at rest at both ends: dx (35 s^4 - 84 s^5 + 70 s^6 - 20 s^7), s = t / T."""
    x = [0.0, 0.0, 0.0, 0.0] + [dx * c / duration**k for c, k in ((35, 4), (-84, 5), (70, 6), (-20, 7))]
    return Poly4D(duration, Poly4D.Poly(x), Poly4D.Poly([0.0] * 8), Poly4D.Poly([0.0] * 8), Poly4D.Poly([0.0] * 8))


def test_an_uploaded_trajectory_is_flown_by_the_planner(tmp_path):
    with served(1) as server, connect(server.uris[0], str(tmp_path)) as scf:
        cf, swarm = scf.cf, server.swarm
        [memory] = cf.mem.get_mems(MemoryElement.TYPE_TRAJ)
        memory.trajectory = [smooth_piece(2.0, 0.5)]
        assert memory.write_data_sync()
        height = HeightLog(cf)
        cf.high_level_commander.takeoff(0.4, 1.0)
        assert wait_flight(server, lambda: abs(height.z - 0.4) < 0.05, 6.0)
        with server.lock:
            start = np.array(swarm.hl.current_goal(0, swarm.t)[0][:3])  # where the planner holds the drone
        cf.high_level_commander.define_trajectory(3, 0, 1)
        cf.high_level_commander.start_trajectory(3, 1.0, relative_position=True)
        assert wait_until(lambda: 0 in swarm.hl.uploaded, 5.0)
        with server.lock:
            trajectory = swarm.hl.uploaded[0]
            elapsed = swarm.t - trajectory.t_begin
            goal = swarm.hl.current_goal(0, swarm.t)[0]
        s = min(elapsed / 2.0, 1.0)
        along = 0.5 * (35 * s**4 - 84 * s**5 + 70 * s**6 - 20 * s**7)
        assert goal[:3] == pytest.approx(start + [along, 0.0, 0.0], abs=0.03)  # the polynomial, from where the drone hovered
        target = start + [0.5, 0.0, 0.0]
        assert wait_flight(server, lambda: swarm.hl.finished[0], 6.0)
        assert swarm.hl.current_goal(0, swarm.t)[0][:3] == pytest.approx(target, abs=1e-6)
        assert wait_flight(server, lambda: np.linalg.norm(swarm.truth_position[0] - target) < 0.1, 3.0)
