"""Issue 15: a flight's outcome comes from what the drones did, and every number it flies with has a physical range.

Param values the firmware accepts but no drone flies with are refused by name before anything connects;
a drone that stays on the floor, climbs too slowly or leaves the arena in takeoff aborts the flight.
"""

import copy
import dataclasses
import re
from pathlib import Path

import pytest

import sim
from cfswarm import cli
from cfswarm.mission import PHYSICAL_RANGES, Mission, MissionError, load_mission, parse_mission
from cfswarm.runner import MissionRunner
from cfswarm.summary import flight_summary
from cfswarm.takeoff import climb_time_s
from firmware_params import ConfigError, load_param_table
from firmware_params.param_bounds import check_params_against_bounds, load_param_bounds

SHORT_MISSION = Path(__file__).resolve().parents[1] / "data" / "missions" / "short-source-seeking.toml"
VECTOR_OR_LISTED = ("arena.", "agents.", "field.center", "field.weights", "field.terms.", "sim.faults.drone_lost.",
                    "sim.faults.lps_outages")
INTEGER_KEYS = {"sim.seed", "mission.success.sources", "mission.success.geofence_interventions"}


def test_every_float_param_has_a_flyable_range_around_its_firmware_default():
    bounds = load_param_bounds()
    for spec in load_param_table():
        if spec.is_float:
            assert spec.full_name in bounds, spec.full_name
        if spec.full_name in bounds:
            bound = bounds[spec.full_name]
            assert bound.low <= spec.default <= bound.high and bound.source and bound.why


def test_a_bounds_table_that_would_refuse_the_firmware_default_is_itself_refused(tmp_path):
    table = tmp_path / "bounds.yaml"
    table.write_text("type: firmware_param_bounds\nversion: '1'\nbounds:\n"
                     "  - {params: [posCtlPid.xKp], low: 3.0, high: 10.0, source: test, why: test}\n")
    with pytest.raises(ConfigError, match=r"bounds\[0\]\.params: posCtlPid.xKp's firmware default 2 lies outside 3..10"):
        load_param_bounds(table)


@pytest.mark.parametrize("name, value", [
    ("posCtlPid.thrustBase", 0), ("posCtlPid.xKp", -1000.0), ("pid_rate.roll_kp", 3e38), ("pid_rate.yaw_kd", -3e38),
    ("velCtlPid.vzKp", -25.0), ("pid_attitude.pitch_kp", 0.0), ("posCtlPid.xVelMax", 50.0), ("posCtlPid.pLimit", 89.0),
])
def test_an_unflyable_param_value_is_refused_by_name(name, value):
    with pytest.raises(ConfigError, match=rf"params\.{name}: .* is outside the flyable range"):
        check_params_against_bounds({name: value}, "flight.yaml")


def test_the_firmware_defaults_pass_the_bounds():
    check_params_against_bounds({spec.full_name: spec.default for spec in load_param_table()}, "defaults")


def test_a_thrust_floor_at_the_firmware_thrust_base_is_refused():
    with pytest.raises(ConfigError, match=r"params\.posCtlPid\.thrustMin: 36000 is not below posCtlPid\.thrustBase"):
        check_params_against_bounds({"posCtlPid.thrustMin": 36000}, "flight.yaml")


def _beyond(low: float, high: float, integer: bool) -> float:
    """A value above the range (or below it where the range reaches the float limit)."""
    value = high * 10 + 1 if high > 0 else high + 1
    return int(value) if integer else float(value)


REQUIRED_SIBLINGS = {"flocking.switch": {"d": 1.0, "level_error": 0.1}}  # a table's keys that have no default


@pytest.mark.parametrize("key", [key for key in PHYSICAL_RANGES if not key.startswith(VECTOR_OR_LISTED)])
def test_every_mission_number_is_refused_above_its_physical_range_naming_its_key(key, source_seeking_raw):
    raw = copy.deepcopy(source_seeking_raw)
    *tables, name = key.split(".")
    table = raw
    for part in tables:
        table = table.setdefault(part, {})
    table.update(REQUIRED_SIBLINGS.get(".".join(tables), {}))
    low, high, _ = PHYSICAL_RANGES[key]
    table[name] = _beyond(low, high, key in INTEGER_KEYS)
    with pytest.raises(MissionError) as refused:
        parse_mission(raw, "m.toml", "m", None)
    assert refused.value.key == key


@pytest.mark.parametrize("key, value", [
    ("safety.min_separation_m", 1e-300), ("field.noise_snr_db", -1e308), ("flocking.epsilon", 1e-9),
    ("mission.takeoff_duration_s", 1e-6), ("sim.peer_radio.rate_hz", 1e-9),
])
def test_a_mission_number_below_its_physical_range_is_refused(key, value, source_seeking_raw):
    raw = copy.deepcopy(source_seeking_raw)
    *tables, name = key.split(".")
    table = raw
    for part in tables:
        table = table.setdefault(part, {})
    table[name] = value
    with pytest.raises(MissionError, match="outside the physical range") as refused:
        parse_mission(raw, "m.toml", "m", None)
    assert refused.value.key == key


@pytest.mark.parametrize("vector, value", [("arena.max", [4000.0, 3000.0, 2500.0]), ("field.center", [2.0, 1e6])])
def test_positions_in_millimetres_are_refused(vector, value, source_seeking_raw):
    raw = copy.deepcopy(source_seeking_raw)
    table, name = vector.split(".")
    raw[table][name] = value
    with pytest.raises(MissionError, match=rf"{vector}: .* outside the physical range -1000..1000 m"):
        parse_mission(raw, "m.toml", "m", None)


@pytest.mark.parametrize("first, second, same", [
    ("udp://127.0.0.1:19850", "udp://localhost:19850", True), ("udp://127.0.0.2:19850", "udp://LOCALHOST:19850", True),
    ("udp://[::1]:19850", "udp://127.0.0.1:19850", True), ("udp://127.0.0.1:19850", "udp://localhost:19851", False),
    ("udp://10.0.0.5:19850", "udp://localhost:19850", False),
])
def test_one_emulated_drone_under_two_loopback_names_is_a_duplicate(first, second, same, source_seeking_raw):
    raw = copy.deepcopy(source_seeking_raw)
    for agent, uri in zip(raw["agents"], (first, second, "udp://127.0.0.1:19900")):
        agent["uri"] = uri
    if same:
        with pytest.raises(MissionError, match=r"agents\[1\]\.uri: duplicate agent"):
            parse_mission(raw, "m.toml", "m", None)
    else:
        assert parse_mission(raw, "m.toml", "m", None).uris[:2] == (first, second)


def test_a_start_on_the_floor_within_a_few_centimetres_loads_and_one_in_the_air_does_not(source_seeking_raw):
    raw = copy.deepcopy(source_seeking_raw)
    raw["agents"][0]["start"] = raw["agents"][0]["start"][:2] + [0.03]
    assert parse_mission(raw, "m.toml", "m", None).starts[0, 2] == 0.03
    raw["agents"][0]["start"] = raw["agents"][0]["start"][:2] + [2.3]
    with pytest.raises(MissionError, match=r"agents\[0\]\.start: z = 2.3 m is not on the floor"):
        parse_mission(raw, "m.toml", "m", None)


def _short_flight(**params: float) -> Mission:
    """The short crazyflie test mission (4 s takeoff hold, 2 s of flock) with params the preflight bounds would refuse."""
    mission = load_mission(SHORT_MISSION).with_overrides(duration_s=2.0)
    return dataclasses.replace(mission, params={**mission.params, **params})


def _fly(mission: Mission):
    transport = sim.open_sim_transport(mission.sim, mission.starts, mission.anchors, realtime=False)
    return MissionRunner(mission, transport, None, out=None).run()


@pytest.mark.parametrize("params, reason", [
    ({"posCtlPid.thrustBase": 0}, r"drone 0 stayed on the floor \(estimated at 0\.\d\d m 4\.0 s after takeoff"),
    ({"posCtlPid.thrustBase": 10000}, r"drone 2 climbed too slowly \(estimated at 0\.\d\d m"),
    ({"posCtlPid.xKp": -1000.0}, r"drone \d left the arena: estimated at .* \(during takeoff\)"),
])
def test_a_drone_that_does_not_reach_its_takeoff_height_aborts_and_the_swarm_lands(params, reason):
    result = _fly(_short_flight(**params))

    assert not result.completed
    assert re.match(reason, result.abort_reason), result.abort_reason
    assert result.abort_reason.endswith("(during takeoff)")
    assert result.landed.all() and result.flock_time_s == 0.0
    assert not result.verdict.met
    assert "ABORTED: drone" in flight_summary(result)


def test_the_same_flight_with_the_firmware_params_completes():
    result = _fly(_short_flight())
    assert result.completed and result.abort_reason is None and result.flock_time_s > 1.9


def test_a_drone_on_the_floor_is_exit_code_1_with_the_reason_in_the_summary(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(cli, "_load", lambda args: _short_flight(**{"posCtlPid.thrustBase": 0}))

    code = cli.main(["fly", "--sim", "--fast", "--mission", str(SHORT_MISSION), "--record", str(tmp_path / "f.arrows")])

    out, err = capsys.readouterr()
    assert code == cli.EXIT_ABORTED, err
    assert "error: abort: drone 0 stayed on the floor" in err
    assert ": ABORTED: drone 0 stayed on the floor" in out and "completed" not in out


def test_the_takeoff_deadline_waits_for_a_climb_the_velocity_cap_slows_beyond_the_plan():
    mission = load_mission(SHORT_MISSION)
    assert climb_time_s(mission) == mission.takeoff_duration_s  # 0.5 m in 3 s, well under 1.1 m/s
    steep = dataclasses.replace(mission, takeoff_height_m=2.0, takeoff_duration_s=1.0)
    assert climb_time_s(steep) == pytest.approx(2.0 / 1.1)
    capped = dataclasses.replace(steep, params={**mission.params, "posCtlPid.zVelMax": 0.2})
    assert climb_time_s(capped) == pytest.approx(2.0 / 0.55)  # the firmware's floor of 0.5 m/s, times 1.1


class _LateLogs:
    """A sim transport whose drone 1 reports a stale state for its first `stale_reads` reads (a busy radio)."""

    def __init__(self, transport, stale_reads: int):
        self.transport, self.stale_reads = transport, stale_reads

    def __getattr__(self, name):
        return getattr(self.transport, name)

    def states(self):
        state = self.transport.states()
        if self.stale_reads > 0:
            self.stale_reads -= 1
            state.valid[1] = False
        return state


@pytest.mark.parametrize("stale_reads, completes", [(5, True), (10**6, False)])
def test_preflight_waits_out_a_late_log_packet_and_refuses_a_drone_that_never_reports(stale_reads, completes):
    mission = _short_flight()
    transport = _LateLogs(sim.open_sim_transport(mission.sim, mission.starts, mission.anchors, realtime=False), stale_reads)
    result = MissionRunner(mission, transport, None, out=None).run()

    assert result.completed is completes
    if not completes:
        assert result.abort_reason == "preflight failed: drone 1: no valid state estimate"
        assert result.flock_time_s == 0.0 and result.landed.all()
