"""The simulated param store: the firmware's table, its refusals, and writes that take effect at once."""

from __future__ import annotations

import numpy as np
import pytest

from firmware_params import load_param_table
from sim.params import ParamError, ParamStore
from tests.sim.conftest import hovering_swarm


def test_every_param_reads_its_table_default_after_boot():
    store = ParamStore(2)
    for spec in load_param_table():
        assert store.get(1, spec.full_name) == pytest.approx(spec.default, rel=1e-6)


def test_unknown_param_raises_param_error_naming_it():
    with pytest.raises(ParamError, match="posCtlPid.zKpp"):
        ParamStore(1).set(0, "posCtlPid.zKpp", 1.0)


def test_read_only_param_refuses_writes():
    with pytest.raises(ParamError, match="read-only"):
        ParamStore(1).set(0, "deck.bcLoco", 0)


def test_integer_params_wrap_like_their_c_type_and_floats_round_to_float32():
    store = ParamStore(1)
    assert store.set(0, "posCtlPid.thrustBase", 65536 + 5) == 5
    assert store.set(0, "posCtlPid.zKp", 0.1) == float(np.float32(0.1))


def test_toc_type_carries_the_persistent_and_read_only_flags():
    store = ParamStore(1)
    assert store.spec("posCtlPid.xKp").toc_type == 0x16
    assert store.spec("posCtlPid.thrustBase").toc_type == 0x19
    assert store.spec("deck.bcLoco").toc_type == 0x48


def test_persistent_store_get_and_clear_per_drone():
    store = ParamStore(2)
    store.set(1, "pid_rate.roll_kd", 3.0)
    assert store.persistent_store(1, "pid_rate.roll_kd")
    assert store.persistent_get_state(1, "pid_rate.roll_kd") == (True, 2.5, 3.0)
    assert store.persistent_get_state(0, "pid_rate.roll_kd") == (False, 2.5, None)
    store.persistent_clear(1, "pid_rate.roll_kd")
    assert store.persistent_get_state(1, "pid_rate.roll_kd")[0] is False


def test_persistent_operations_refuse_params_that_are_not_persistent():
    with pytest.raises(ParamError, match="not persistent"):
        ParamStore(1).persistent_store(0, "stabilizer.controller")


def test_a_gain_write_changes_the_flight_at_once():
    swarm = hovering_swarm(settle_s=1.0)
    swarm.params.set(0, "posCtlPid.zKp", 0.0)
    swarm.params.set(0, "posCtlPid.zKi", 0.0)
    swarm.params.set(0, "velCtlPid.vzKi", 0.0)
    swarm.params.set(0, "velCtlPid.vzKp", 0.0)
    swarm.params.set(0, "posCtlPid.thrustBase", 30000)
    swarm.step(1.0)
    assert swarm.truth_position[0, 2] < 0.3


def test_reset_estimation_restarts_the_filter_and_reads_back_zero():
    swarm = hovering_swarm(settle_s=1.0)
    swarm.params.set(0, "kalman.initialZ", 2.0)
    swarm.params.set(0, "kalman.resetEstimation", 1)
    assert swarm.params.get(0, "kalman.resetEstimation") == 0
    assert swarm.est_position[0, 2] == pytest.approx(2.0, abs=0.05)


def test_unmodelled_controller_is_refused_and_the_old_one_kept(swarm):
    with pytest.raises(ParamError, match="not modelled"):
        swarm.params.set(0, "stabilizer.controller", 3)
    assert swarm.params.get(0, "stabilizer.controller") == 1
