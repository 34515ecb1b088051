"""The radio budget: drones grouped by Crazyradio, the exchanges a flight needs against what the dongle carries,
and fly refusing an over-budget swarm before it connects."""

from pathlib import Path

import pytest

from cfswarm import cli
from cfswarm.radio_budget import check_radio_budget, flight_traffic, parse_radio_uri, radio_budgets
from firmware_params import ConfigError
from firmware_params.radio import DEFAULT_RADIO_PARAMS, RadioParams, load_radio_params

MISSIONS = Path(cli.__file__).resolve().parent / "missions"


def radio_uris(count: int, dongle: int = 0, channel: int = 80) -> list[str]:
    return [f"radio://{dongle}/{channel}/2M/E7E7E7E7{index:02X}" for index in range(count)]


def test_a_radio_uri_is_read_as_cflib_reads_it_with_its_defaults():
    link = parse_radio_uri("radio://1/90/250K/E7E7E7E701")
    assert (link.dongle, link.channel, link.data_rate, link.address) == ("1", 90, "250K", "E7E7E7E701")
    default = parse_radio_uri("radio://0")
    assert (default.channel, default.data_rate, default.address) == (2, "2M", "E7E7E7E7E7")
    assert parse_radio_uri("radio://0/80/2M/1").address == "0000000001"
    for other in ("usb://0", "udp://127.0.0.1:19850", "serial://ttyAMA0"):
        assert parse_radio_uri(other) is None


@pytest.mark.parametrize("uri, phrase", [
    ("radio://0/126/2M", "channel '126' must be an integer 0..125"),
    ("radio://0/eighty", "channel 'eighty'"),
    ("radio://0/80/3M", "data rate '3M' must be one of 250K, 1M, 2M"),
    ("radio://0/80/2M/E7E7XYZ", "address 'E7E7XYZ' must be 1 to 10 hex digits"),
    ("radio:///80", "no Crazyradio index"),
])
def test_a_radio_uri_cflib_would_refuse_or_misread_names_what_is_wrong(uri, phrase):
    with pytest.raises(ConfigError, match=phrase):
        parse_radio_uri(uri)


def test_the_traffic_is_the_mission_rate_the_log_blocks_and_the_pings():
    params = load_radio_params()
    traffic = flight_traffic(100.0, params)
    assert traffic.log_periods_ms == (10, 100)  # the state block at the mission rate, the variance block at 10 Hz
    assert traffic.uplink_hz == 110.0 and traffic.downlink_hz == 120.0
    assert traffic.exchanges_hz == 120.0  # the downlink only rides in acks: the busier direction decides


def test_one_drone_per_dongle_fits_where_three_sharing_one_do_not():
    apart = radio_budgets([*radio_uris(1, 0), *radio_uris(1, 1), *radio_uris(1, 2)], 100.0)
    assert [b.dongle for b in apart] == ["0", "1", "2"] and all(b.fits for b in apart)
    assert apart[0].capacity_hz == pytest.approx(1250.0)  # nothing to reconfigure between exchanges
    shared = radio_budgets(radio_uris(3), 100.0)
    assert len(shared) == 1 and not shared[0].fits
    assert shared[0].needed_hz == 360.0
    assert shared[0].capacity_hz == pytest.approx(1 / (0.0008 + 0.0025))  # the address changes every exchange


def test_drones_on_different_channels_of_one_dongle_cost_a_second_setting_change():
    same = radio_budgets(radio_uris(2, channel=80), 50.0)[0]
    mixed = radio_budgets([radio_uris(1, channel=80)[0], "radio://0/90/2M/E7E7E7E701"], 50.0)[0]
    assert mixed.capacity_hz == pytest.approx(1 / (0.0008 + 2 * 0.0025))
    assert mixed.capacity_hz < same.capacity_hz


def test_the_refusal_gives_the_numbers_and_a_rate_that_fits():
    with pytest.raises(ConfigError) as refused:
        check_radio_budget(radio_uris(3), 100.0)
    message = str(refused.value)
    assert message.startswith("--uris: over the radio budget")
    assert "3 drone(s) on channel(s) 80 need 360 exchanges/s" in message
    assert "it carries 303/s with them, 227/s usable" in message
    assert "mission.rate_hz <= 65" in message and "3 Crazyradios at this rate, at most 1 drone(s) each" in message
    assert "fewer log blocks" in message
    assert check_radio_budget(radio_uris(3), 65.0)[0].fits  # the rate it offers does fit
    assert not radio_budgets(radio_uris(3), 66.0)[0].fits


def test_emulated_drones_have_no_radio_budget_unless_asked_for():
    udp = [f"udp://127.0.0.1:{19850 + index}" for index in range(6)]
    assert radio_budgets(udp, 100.0) == []
    assert check_radio_budget(udp, 100.0) == []
    emulated = radio_budgets(udp, 100.0, emulated_radio=True)
    assert len(emulated) == 1 and len(emulated[0].links) == 6 and not emulated[0].fits
    with pytest.raises(ConfigError, match="the emulated Crazyradio"):
        check_radio_budget(udp, 100.0, emulated_radio=True)


def test_a_smaller_usable_share_refuses_sooner():
    generous = RadioParams(exchange_s=0.0008, setting_change_s=0.0025, usable_fraction=1.0, ping_hz=10.0)
    strict = RadioParams(exchange_s=0.0008, setting_change_s=0.0025, usable_fraction=0.5, ping_hz=10.0)
    assert radio_budgets(radio_uris(4), 50.0, generous)[0].fits
    assert not radio_budgets(radio_uris(4), 50.0, strict)[0].fits


@pytest.mark.parametrize("line, key", [
    ("exchange_s: -0.001", "exchange_s"),
    ("usable_fraction: 1.5", "usable_fraction"),
    ("ping_hz: .nan", "ping_hz"),
    ("retries: 3", "retries"),
])
def test_a_bad_radio_file_names_its_key(tmp_path, line, key):
    good = DEFAULT_RADIO_PARAMS.read_text()
    name = line.split(":")[0]
    lines = [text for text in good.splitlines() if not text.startswith(f"{name}:")]
    path = tmp_path / "radio.yaml"
    path.write_text("\n".join([*lines, line]) + "\n")
    with pytest.raises(ConfigError, match=f"radio.yaml: {key}: "):
        load_radio_params(path)


def test_fly_refuses_an_over_budget_swarm_before_connecting(tmp_path, monkeypatch, capsys):
    mission = tmp_path / "fast.toml"
    text = (MISSIONS / "source-seeking.toml").read_text()
    assert "rate_hz = 50.0" in text
    mission.write_text(text.replace("rate_hz = 50.0", "rate_hz = 100.0", 1))
    opened = []
    monkeypatch.setattr(cli, "_open_transport", lambda *args: opened.append(args))
    monkeypatch.chdir(tmp_path)
    code = cli.main(["fly", "--uris", ",".join(radio_uris(3)), "--mission", str(mission)])
    err = capsys.readouterr().err
    assert code == 2
    assert "over the radio budget" in err and "mission.rate_hz <= 65" in err and "nothing flew." in err
    assert opened == [] and not (tmp_path / "flights").exists()  # nothing connected, no record left


def test_a_mission_can_ask_for_its_emulated_drones_to_be_budgeted_as_on_one_crazyradio(tmp_path, monkeypatch, capsys):
    mission = tmp_path / "budgeted.toml"
    text = (MISSIONS / "source-seeking.toml").read_text().replace("rate_hz = 50.0", "rate_hz = 100.0", 1)
    assert text.count("\n[sim]\n") == 1
    mission.write_text(text.replace("\n[sim]\n", "\n[sim]\nradio_budget = true\n", 1))
    opened = []
    monkeypatch.setattr(cli, "_open_transport", lambda *args: opened.append(args))
    monkeypatch.chdir(tmp_path)
    udp = ",".join(f"udp://127.0.0.1:{19850 + index}" for index in range(3))
    assert cli.main(["fly", "--uris", udp, "--mission", str(mission)]) == 2
    assert "the emulated Crazyradio ([sim] radio_budget)" in capsys.readouterr().err
    assert opened == []
