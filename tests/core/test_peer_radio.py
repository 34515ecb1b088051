"""The peer-to-peer radio option ([sim.peer_radio]): what an on-board agent hears of its neighbours, replayed bit for bit."""

import copy
import json

import numpy as np
import pytest

import cfswarm.flocking_filter as flocking_filter
from cfswarm.control_loop import ControlLoop
from cfswarm.graph import neighbour_pairs
from cfswarm.mission import parse_mission
from cfswarm.peer_radio import PeerRadio
from cfswarm.sim_config import DEFAULT_LATENCY_S, DEFAULT_LOSS, DEFAULT_RATE_HZ, PeerRadioConfig
from cfswarm.record import Recorder, metadata, read
from cfswarm.replay import check_record
from cfswarm.swarm_state import SwarmState
from flights import fly, point_mass

DT = 0.02  # the built-in missions' 50 Hz tick


def with_radio(raw, **radio):
    raw = copy.deepcopy(raw)
    raw.setdefault("sim", {})["peer_radio"] = radio
    return raw


def moving_states(mission, ticks, t0=20.0, seed=3):
    """SwarmStates of the mission's agents drifting in straight lines at the flight height (psi measured)."""
    rng = np.random.default_rng(seed)
    start = np.column_stack([mission.starts[:, :2], np.full(mission.n_agents, mission.takeoff_height_m)])
    velocity = np.column_stack([rng.uniform(-0.2, 0.2, (mission.n_agents, 2)), np.zeros(mission.n_agents)])
    for k in range(ticks):
        positions = start + velocity * k * DT
        yield SwarmState(t0 + k * DT, positions, velocity.copy(), np.ones(mission.n_agents, dtype=bool),
                         mission.field.value(positions))


def test_off_by_default_the_fit_uses_the_ground_stations_values_and_communication_pairs(source_seeking_raw, monkeypatch):
    mission = parse_mission(source_seeking_raw, "<test>", "test", None)
    assert mission.sim.peer_radio is None and mission.flocking.peer_radio is None
    seen = []
    tick = flocking_filter._tick

    def spy(dt, arrays, *rest):
        named = flocking_filter.TickArrays(*arrays)
        k = named.x.shape[0]
        seen.append((named.x.copy(), named.signed_psi.copy(), named.fit_positions[:k].copy(), named.fit_psi[:k].copy(),
                     named.fit_pairs.copy()))
        return tick(dt, arrays, *rest)

    monkeypatch.setattr(flocking_filter, "_tick", spy)
    loop = ControlLoop(mission)
    for k, state in enumerate(moving_states(mission, 20)):
        if k == 0:
            loop.start(state)
        loop.step(state, None)
    assert loop.filter.radio is None
    for x, psi, fit_x, fit_psi, fit_pairs in seen:
        assert np.array_equal(fit_x, x) and np.array_equal(fit_psi, psi)
        communication = neighbour_pairs(x, mission.flocking.comm_range)
        assert np.array_equal(fit_pairs[: communication.shape[0]], communication)  # then the own samples (memory_s)
        assert np.all(fit_pairs[communication.shape[0]:, 1] >= x.shape[0])


def test_a_perfect_radio_at_the_tick_rate_gives_the_ground_stations_gradients(source_seeking_raw):
    """No loss, no latency, a broadcast every tick: the directed packets carry the same values as today's pairs."""
    off = parse_mission(source_seeking_raw, "<test>", "test", None)
    on = parse_mission(with_radio(source_seeking_raw, rate_hz=50.0, latency_s=0.0, loss=0.0), "<test>", "test", None)
    loops = ControlLoop(off), ControlLoop(on)
    compared = 0
    for k, state in enumerate(moving_states(off, 200)):
        if k == 0:
            for loop in loops:
                loop.start(state)
        a, b = (loop.step(state, None).output for loop in loops)
        if k >= 1:  # every drone has broadcast once its timer's phase (within one tick) has passed
            np.testing.assert_allclose(b.gradient, a.gradient, rtol=1e-9, atol=1e-12)
            assert np.array_equal(a.gradient_ok, b.gradient_ok)
            compared += 1
    assert compared == 199


def test_the_channel_delivers_with_the_configured_loss_rate_latency_and_broadcast_rate():
    n, ticks, rate, latency, loss = 6, 5000, 10.0, 0.06, 0.25
    radio = PeerRadio(PeerRadioConfig(rate_hz=rate, latency_s=latency, loss=loss, seed=7), n, 2, 0.0)
    rng = np.random.default_rng(0)
    index = np.arange(n)
    previous = radio.held_sent.copy()
    arrival_ages = []
    for k in range(ticks):
        t = k * DT
        radio.tick(t, rng.uniform(0, 4, (n, 2)), rng.normal(size=n), index)
        fresh = radio.held_sent != previous
        fresh &= ~np.isnan(radio.held_sent)
        arrival_ages.extend(radio.ages(t)[fresh].tolist())
        previous = radio.held_sent.copy()
    offered = radio.sent
    delivered = radio.delivered
    expected_offered = n * (n - 1) * ticks * DT * rate
    assert abs(offered - expected_offered) <= n * (n - 1)  # every drone broadcasts rate_hz times a second
    sigma = np.sqrt(offered * loss * (1 - loss))
    assert abs((offered - delivered) - offered * loss) < 4 * sigma  # losses independent at the configured rate
    ages = np.array(arrival_ages)
    assert ages.min() >= latency - 1e-9 and ages.max() < latency + DT  # delivered at the first tick past the latency
    assert len(arrival_ages) == delivered  # each delivery replaced the receiver's packet from that sender


def test_losses_are_independent_per_receiver_and_seeded_by_the_mission():
    def deliveries(seed):
        radio = PeerRadio(PeerRadioConfig(rate_hz=50.0, latency_s=0.0, loss=0.5, seed=seed), 3, 2, 0.0)
        heard = []
        for k in range(400):
            radio.tick(k * DT, np.full((3, 2), float(k)), np.zeros(3), np.arange(3))
            heard.append(~np.isnan(radio.held_psi) & (radio.held_sent == k * DT))
        return np.array(heard)  # (ticks, receiver, sender)

    a, b, c = deliveries(1), deliveries(1), deliveries(2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    pairs = a[50:, [1, 2], [0, 0]].astype(float)  # agents 1 and 2 hearing agent 0's broadcasts
    assert abs(np.corrcoef(pairs.T)[0, 1]) < 0.15  # one receiver's loss says nothing about another's
    assert 0.4 < pairs.mean() < 0.6


def test_a_lost_packet_leaves_the_agent_on_its_older_data(source_seeking_raw):
    """With loss, an agent fits on where its neighbours were when it last heard them, however long ago."""
    def ages_and_points(loss):
        raw = with_radio(source_seeking_raw, rate_hz=10.0, latency_s=0.02, loss=loss)
        mission = parse_mission(raw, "<test>", "test", None)
        filt = flocking_filter.FlockingFilter(mission.flocking, mission.law, mission.field, mission.takeoff_height_m)
        states = list(moving_states(mission, 500))
        oldest = 0.0
        for k, state in enumerate(states):
            filt.step(DT, state)
            radio = filt.radio
            ages = radio.ages(state.t)
            heard = ~np.isnan(ages)
            oldest = max(oldest, float(np.nanmax(ages, initial=0.0)))
            # what i holds from j is where j was at the broadcast (straight-line motion), not where it is now
            for i, j in np.argwhere(heard):
                sent = int(round((radio.held_sent[i, j] - states[0].t) / DT))
                assert np.array_equal(radio.held_position[i, j], states[sent].positions[j, :2])
                assert radio.held_psi[i, j] == mission.field.sign * states[sent].psi[j]
        return oldest

    period, latency = 0.1, 0.02
    assert ages_and_points(0.0) < latency + period + DT  # every broadcast arrives: never older than one period
    assert ages_and_points(0.5) > latency + 3 * period  # runs of lost packets: the agent keeps the older one


def test_agents_never_heard_from_are_left_out_of_the_fit():
    radio = PeerRadio(PeerRadioConfig(rate_hz=1.0, latency_s=0.5, loss=0.0, seed=1), 3, 2, 0.0)
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    psi = np.array([0.0, 1.0, 2.0])
    points, values, pairs = radio.extend(x, psi, np.arange(3), 5.0)
    assert np.array_equal(points, x) and np.array_equal(values, psi) and pairs.shape == (0, 2)
    for k in range(int(2.0 / DT)):  # a broadcast each second, delivered half a second later
        radio.tick(k * DT, x, psi, np.arange(3))
    points, values, pairs = radio.extend(x, psi, np.arange(3), 5.0)
    assert pairs.shape == (6, 2) and np.all(pairs[:, 0] != pairs[:, 1])
    assert set(map(tuple, pairs.tolist())) == {(i, 3 + p) for p, i in enumerate(sorted([0, 0, 1, 1, 2, 2]))}
    assert np.array_equal(values[pairs[:, 1]], psi[[1, 2, 0, 2, 0, 1]])
    _, _, near = radio.extend(x, psi, np.arange(3), 1.2)  # agents 1 and 2 are 1.41 m apart: out of each other's range
    assert near.shape == (4, 2)


def test_a_flight_with_the_peer_radio_replays_bit_for_bit_and_records_it_in_force(tmp_path, source_seeking_raw):
    raw = with_radio(point_mass(source_seeking_raw), loss=0.3)
    raw["mission"]["duration_s"] = 10.0
    path = tmp_path / "radio.arrows"
    recorder = Recorder(path, raw, raw["sim"]["seed"], {"in_force": json.dumps(
        parse_mission(raw, "<test>", "test", None).in_force(), sort_keys=True)})
    try:
        result = fly(raw, recorder)
    finally:
        recorder.close()
    assert result.completed
    table = read(path)
    ticks, difference = check_record(table, str(path))
    assert ticks == 500 and difference is None
    in_force = metadata(table)["in_force"]
    in_force = json.loads(in_force) if isinstance(in_force, str) else in_force
    assert in_force["neighbour_data"] == "peer_radio"
    assert in_force["peer_radio_rate_hz"] == DEFAULT_RATE_HZ and in_force["peer_radio_latency_s"] == DEFAULT_LATENCY_S
    assert in_force["peer_radio_loss"] == 0.3


def test_the_radio_changes_the_flight_and_its_seed_changes_the_losses(tmp_path, source_seeking_raw):
    def references(raw):
        raw = copy.deepcopy(raw)
        raw["mission"]["duration_s"] = 4.0
        path = tmp_path / f"f{len(list(tmp_path.iterdir()))}.arrows"
        recorder = Recorder(path, raw, raw["sim"]["seed"])
        try:
            fly(raw, recorder)
        finally:
            recorder.close()
        return read(path).column("ref_vx").to_numpy()

    base = point_mass(source_seeking_raw)
    off, on = references(base), references(with_radio(base))
    assert not np.array_equal(off, on)
    assert np.array_equal(on, references(with_radio(base)))


def test_in_force_says_the_ground_station_holds_the_neighbours_data_by_default(source_seeking_raw):
    in_force = parse_mission(source_seeking_raw, "<test>", "test", None).in_force()
    assert in_force["neighbour_data"] == "ground_station" and "peer_radio_loss" not in in_force


def test_an_empty_table_turns_the_radio_on_at_the_cited_defaults(source_seeking_raw):
    mission = parse_mission(with_radio(source_seeking_raw), "<test>", "test", None)
    assert mission.sim.peer_radio == PeerRadioConfig(DEFAULT_RATE_HZ, DEFAULT_LATENCY_S, DEFAULT_LOSS, seed=1)
    assert mission.with_overrides(seed=9).flocking.peer_radio.seed == 9


@pytest.mark.parametrize("radio, key, phrase", [
    ({"loss": 1.0}, "sim.peer_radio.loss", "must be below 1"),
    ({"loss": -0.1}, "sim.peer_radio.loss", "must be >= 0.0"),
    ({"rate_hz": 0}, "sim.peer_radio.rate_hz", "must be > 0"),
    ({"rate_hz": 60.0}, "sim.peer_radio.rate_hz", "above the control rate"),
    ({"latency_s": 2.0}, "sim.peer_radio.latency_s", "must be <= 1.0"),
    ({"jitter_s": 0.01}, "sim.peer_radio.jitter_s", "unknown key"),
])
def test_bad_peer_radio_values_name_the_key(source_seeking_raw, radio, key, phrase):
    from cfswarm.mission import MissionError

    with pytest.raises(MissionError) as error:
        parse_mission(with_radio(source_seeking_raw, **radio), "m.toml", "m", None)
    assert f"m.toml: {key}: " in str(error.value) and phrase in str(error.value)
