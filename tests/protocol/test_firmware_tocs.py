"""The emulated firmware's TOCs hold what firmware 2026.08 builds for a CF2.1 with a Loco deck, read through plain cflib."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

from cfswarm.cflib_backend.transport import init_cflib_drivers
from firmware_params import ConfigError
from firmware_params.firmware_toc import load_firmware_toc
from sim.crtp_services.toc import PARAM_CORE, ParamToc
from sim.loopback import served
from sim.params import ParamStore

CONNECT_S = 20.0
# What cfclient 2026.8.1's tabs and cflib's examples ask for, by kind.
ASKED_PARAMS = (
    "cpu.flash", "cpu.id0", "cpu.id1", "cpu.id2", "deck.bcLoco", "deck.bcDWM1000", "deck.bcFlow2", "deck.bcZRanger2",
    "deck.bcMultiranger", "deck.bcLighthouse4", "deck.bcAI", "deck.bcUSD", "deck.bcLedRing", "deck.bcBuzzer",
    "stabilizer.estimator", "stabilizer.controller", "kalman.resetEstimation", "loco.mode", "commander.enHighLevel",
    "system.selftestPassed", "pm.lowVoltage", "ring.effect", "motorPowerSet.enable", "health.startPropTest",
)
ASKED_LOGS = (
    "kalman.stateX", "kalman.stateY", "kalman.stateZ", "stateEstimate.z", "posCtl.targetX", "posCtl.targetVZ",
    "controller.cmd_thrust", "controller.roll", "ranging.state", "ranging.distance0", "ranging.distance7",
    "pm.vbat", "pm.batteryLevel", "radio.rssi", "radio.isConnected", "stabilizer.thrust", "motor.m1", "motor.m4",
    "health.motorPass", "sys.canfly", "sys.isFlying", "sys.isTumbled", "supervisor.info", "tdoa2.cc0", "twr.rangingPerSec0",
    "loco.mode", "baro.asl", "gyro.x", "acc.z",
)


@pytest.fixture
def plain_cf(tmp_path):
    """A context that connects plain cflib (its own param reader, no cfswarm link layer) to served drones."""
    init_cflib_drivers()

    def connect(uri: str) -> SyncCrazyflie:
        scf = SyncCrazyflie(uri, cf=Crazyflie(rw_cache=str(tmp_path)))
        opened = threading.Event()
        failure: list = []
        threading.Thread(target=_open, args=(scf, failure, opened), daemon=True).start()
        assert opened.wait(CONNECT_S), f"{uri} never connected"
        assert not failure, failure
        return scf

    return connect


def _open(scf: SyncCrazyflie, failure: list, opened: threading.Event) -> None:
    """open_link has no timeout of its own: run it in a thread the test waits on for a bounded time."""
    try:
        scf.open_link()
    except Exception as exc:  # reported by the test, not lost in the thread
        failure.append(exc)
    finally:
        opened.set()


def test_every_param_value_arrives_through_cflibs_own_reader(plain_cf):
    with served(1) as server:
        scf = plain_cf(server.uris[0])
        try:
            scf.wait_for_params()
            names = [f"{group}.{name}" for group, elements in scf.cf.param.toc.toc.items() for name in elements]
            assert len(names) == len(server.firmware.param_toc)
            values = scf.cf.param.values
            missing = [n for n in names if n.split(".")[1] not in values.get(n.split(".")[0], {})]
            assert not missing
            assert scf.cf.param.is_updated  # all_updated fired during the connect
            answered: set[str] = set()
            everything = threading.Event()

            def on_update(name: str, _value: str) -> None:
                answered.add(name)
                if len(answered) == len(names):
                    everything.set()

            for group in scf.cf.param.toc.toc:
                scf.cf.param.add_update_callback(group=group, cb=on_update)
            scf.cf.param.request_update_of_all_params()
            assert everything.wait(CONNECT_S), f"{len(names) - len(answered)} of {len(names)} params never answered"
        finally:
            scf.close_link()


def test_the_params_and_logs_cfclient_and_cflibs_examples_ask_for_are_there(plain_cf):
    with served(1) as server:
        scf = plain_cf(server.uris[0])
        try:
            params, logs = scf.cf.param.toc, scf.cf.log.toc
            assert [n for n in ASKED_PARAMS if params.get_element_by_complete_name(n) is None] == []
            assert [n for n in ASKED_LOGS if logs.get_element_by_complete_name(n) is None] == []
            assert params.get_element_by_complete_name("deck.bcZRanger") is not None  # DECK_FLOW selects DECK_ZRANGER; cfclient reads it
        finally:
            scf.close_link()


def test_deck_flags_show_only_the_loco_deck(plain_cf):
    with served(1) as server:
        scf = plain_cf(server.uris[0])
        try:
            scf.wait_for_params()
            decks = {name: int(value) for name, value in scf.cf.param.values["deck"].items()}
            assert {name for name, value in decks.items() if value} == {"bcLoco", "bcDWM1000"}
            assert len(decks) >= 15
            assert int(scf.cf.param.get_value("cpu.flash")) == 1024
        finally:
            scf.close_link()


def test_every_drone_has_its_own_cpu_id():
    with served(3) as server:
        ids = {tuple(server.swarm.params.get(i, f"cpu.id{k}") for k in range(3)) for i in range(3)}
        assert len(ids) == 3


def test_toc_types_and_flags_are_the_firmware_tables():
    toc = load_firmware_toc()
    store = ParamStore(1)
    by_name = {entry.spec.full_name: entry for entry in toc.params}
    assert by_name["cpu.flash"].spec.readonly and by_name["cpu.flash"].core
    assert by_name["posCtlPid.thrustBase"].spec.persistent and by_name["posCtlPid.thrustBase"].spec.type_code == 0x09
    assert by_name["supervisor.tmblChckEn"].spec.persistent  # supervisor.c: PARAM_UINT8 | PARAM_PERSISTENT
    param_toc = ParamToc.from_store(store)
    flash = param_toc.entries[param_toc.ids["cpu.flash"]]
    assert flash.type_byte == 0x09 | 0x40 | PARAM_CORE
    groups = {v.group for v in toc.logs}
    assert {"kalman", "ranging", "posCtl", "controller", "motor", "health", "pm", "radio", "tdoa2", "twr"} <= groups


def test_a_modelled_param_missing_from_the_toc_is_refused(tmp_path):
    source = load_firmware_toc.__globals__["DEFAULT_FIRMWARE_TOC"].read_text()
    broken = tmp_path / "toc.yaml"
    broken.write_text(source.replace("      - {name: thrustBase, type: uint16, flags: [persistent]}\n", ""))
    with pytest.raises(ConfigError, match="posCtlPid.thrustBase: is modelled in firmware_params.yaml"):
        load_firmware_toc(broken)


def test_a_modelled_param_of_another_type_is_refused(tmp_path):
    source = load_firmware_toc.__globals__["DEFAULT_FIRMWARE_TOC"].read_text()
    broken = tmp_path / "toc.yaml"
    broken.write_text(source.replace("{name: thrustBase, type: uint16,", "{name: thrustBase, type: float,"))
    with pytest.raises(ConfigError, match="posCtlPid.thrustBase.type: type code 0x06 differs"):
        load_firmware_toc(broken)


def test_live_log_values_are_the_simulated_drones(plain_cf):
    with served(1) as server:
        scf = plain_cf(server.uris[0])
        try:
            samples: list[dict] = []
            got = threading.Event()
            config = LogConfig(name="live", period_in_ms=50)
            for name in ("kalman.stateX", "kalman.stateY", "kalman.stateZ", "stateEstimate.x", "ranging.distance0",
                         "ranging.state", "sys.canfly", "motor.m1"):
                config.add_variable(name)
            config.data_received_cb.add_callback(lambda ts, data, conf: (samples.append(data), got.set()))
            scf.cf.log.add_config(config)
            config.start()
            assert got.wait(5.0)
            config.stop()
            sample = samples[-1]
            with server.lock:
                truth = np.array(server.swarm.truth_position[0])
                anchors = server.swarm.anchors
            assert sample["kalman.stateX"] == pytest.approx(sample["stateEstimate.x"])
            assert abs(sample["kalman.stateZ"]) < 0.1  # resting on the floor
            anchor0 = anchors.positions[list(anchors.ids).index(0)]
            assert sample["ranging.distance0"] == pytest.approx(math.dist(truth, anchor0), abs=0.01)
            assert sample["ranging.state"] == sum(1 << int(a) for a in anchors.ids if a < 16)
            assert sample["sys.canfly"] == 1 and sample["motor.m1"] == 0
        finally:
            scf.close_link()
