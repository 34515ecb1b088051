"""The radio budget: whether the drones sharing a Crazyradio fit in what it can carry, checked before connecting.

One dongle serves its links one request/ack exchange at a time and the Crazyflie answers only in acks, so a
flight needs, per drone, as many exchanges as the busier direction has packets (setpoints and pings up; log
blocks and ping echoes down). Figures and their sources: firmware_params/radio.yaml.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from urllib.parse import urlparse

from firmware_params.errors import ConfigError
from firmware_params.radio import RadioParams, load_radio_params

RADIO_SCHEME = "radio://"
MAX_CHANNEL = 125  # nRF24: 2400 + channel MHz, 0..125 ([CFL] drivers/crazyradio.py)
DATA_RATES = ("250K", "1M", "2M")
DEFAULT_CHANNEL, DEFAULT_DATA_RATE, DEFAULT_ADDRESS = 2, "2M", "E7E7E7E7E7"  # cflib's parse_uri defaults
EMULATED_DONGLE = "sim"  # UDP drones budgeted as if one Crazyradio served them ([sim] radio_budget)


@dataclass(frozen=True)
class RadioLink:
    """One drone's Crazyradio link: the dongle (radio://N/...), channel, data rate and address of its URI."""

    uri: str
    dongle: str
    channel: int
    data_rate: str
    address: str


def parse_radio_uri(uri: str) -> RadioLink | None:
    """The radio settings of a radio:// URI the way cflib reads it (None for usb://, serial://, udp://...).

    A radio URI cflib would refuse or misread (a channel beyond 125, an unknown data rate, an address that is
    not 1-10 hex digits) is a ConfigError on --uris.
    """
    if not uri.startswith(RADIO_SCHEME):
        return None
    parsed = urlparse(uri)
    dongle = parsed.netloc
    if not dongle:
        raise ConfigError("--uris", None, f"{uri}: no Crazyradio index; write radio://0/80/2M/E7E7E7E7E7")
    path = [part for part in parsed.path.split("/") if part]
    if len(path) > 3:
        raise ConfigError("--uris", None, f"{uri}: expected radio://DONGLE/CHANNEL/RATE/ADDRESS")
    channel_text = path[0] if path else str(DEFAULT_CHANNEL)
    if not channel_text.isdigit() or int(channel_text) > MAX_CHANNEL:
        raise ConfigError("--uris", None, f"{uri}: channel {channel_text!r} must be an integer 0..{MAX_CHANNEL}")
    rate = path[1].upper() if len(path) > 1 else DEFAULT_DATA_RATE
    if rate not in DATA_RATES:
        raise ConfigError("--uris", None, f"{uri}: data rate {path[1]!r} must be one of {', '.join(DATA_RATES)}")
    address = path[2].upper() if len(path) > 2 else DEFAULT_ADDRESS
    if not 1 <= len(address) <= 10 or any(c not in "0123456789ABCDEF" for c in address):
        raise ConfigError("--uris", None, f"{uri}: address {path[2]!r} must be 1 to 10 hex digits")
    return RadioLink(uri, dongle, int(channel_text), rate, address.rjust(10, "0"))


@dataclass(frozen=True)
class DroneTraffic:
    """One drone's packets per second in a flight: setpoints and pings up, log blocks and ping echoes down."""

    setpoint_hz: float
    log_periods_ms: tuple[int, ...]
    ping_hz: float

    @property
    def uplink_hz(self) -> float:
        return self.setpoint_hz + self.ping_hz

    @property
    def log_hz(self) -> float:
        return sum(1000.0 / period for period in self.log_periods_ms)

    @property
    def downlink_hz(self) -> float:
        return self.log_hz + self.ping_hz

    @property
    def exchanges_hz(self) -> float:
        """Exchanges the drone needs: each carries one packet each way, so the busier direction decides."""
        return max(self.uplink_hz, self.downlink_hz)

    def describe(self) -> str:
        logs = " + ".join(f"{1000.0 / p:g}" for p in self.log_periods_ms)
        return (f"up {self.setpoint_hz:g} setpoints + {self.ping_hz:g} pings, "
                f"down {logs} log packets ({len(self.log_periods_ms)} blocks) + {self.ping_hz:g} ping echoes")


def flight_traffic(rate_hz: float, params: RadioParams) -> DroneTraffic:
    """What cfswarm's flight sends and logs per drone at mission rate `rate_hz` (cfswarm.cflib_backend.transport)."""
    from cfswarm.cflib_backend.transport import VARIANCE_PERIOD_MS, log_period_ms

    return DroneTraffic(float(rate_hz), (log_period_ms(rate_hz), VARIANCE_PERIOD_MS), params.ping_hz)


@dataclass(frozen=True)
class DongleBudget:
    """The links on one Crazyradio, the exchanges they need and what the dongle carries with them on it."""

    dongle: str
    links: tuple[RadioLink, ...]
    traffic: DroneTraffic
    capacity_hz: float
    usable_hz: float

    @property
    def needed_hz(self) -> float:
        return len(self.links) * self.traffic.exchanges_hz

    @property
    def fits(self) -> bool:
        return self.needed_hz <= self.usable_hz

    def describe(self) -> str:
        channels = sorted({link.channel for link in self.links})
        where = f"Crazyradio {self.dongle}" if self.dongle != EMULATED_DONGLE else "the emulated Crazyradio ([sim] radio_budget)"
        return (f"{where}: {len(self.links)} drone(s) on channel(s) {', '.join(map(str, channels))} need "
                f"{self.needed_hz:.0f} exchanges/s ({self.traffic.exchanges_hz:.0f} each: {self.traffic.describe()}); "
                f"it carries {self.capacity_hz:.0f}/s with them, {self.usable_hz:.0f}/s usable")


def exchange_cost_s(links: Sequence[RadioLink], params: RadioParams) -> float:
    """Mean time of one exchange when the dongle serves `links` in turn: the USB round trip plus one control
    transfer for each setting (address, channel, data rate) that differs from the previous link's."""
    if len(links) < 2:
        return params.exchange_s
    changes = 0
    for here, following in zip(links, [*links[1:], links[0]]):
        changes += (here.address != following.address) + (here.channel != following.channel) \
            + (here.data_rate != following.data_rate)
    return params.exchange_s + params.setting_change_s * changes / len(links)


def dongle_budget(dongle: str, links: Sequence[RadioLink], traffic: DroneTraffic, params: RadioParams) -> DongleBudget:
    capacity = 1.0 / exchange_cost_s(links, params)
    return DongleBudget(dongle, tuple(links), traffic, capacity, capacity * params.usable_fraction)


def radio_budgets(uris: Sequence[str], rate_hz: float, params: RadioParams | None = None,
                  emulated_radio: bool = False) -> list[DongleBudget]:
    """One budget per Crazyradio among `uris` at mission rate `rate_hz`; usb://, serial:// and udp:// links use none,
    except that with `emulated_radio` the udp:// drones share one emulated dongle on one channel."""
    params = params or load_radio_params()
    groups: dict[str, list[RadioLink]] = {}
    for index, uri in enumerate(uris):
        link = parse_radio_uri(uri)
        if link is None and emulated_radio and uri.startswith("udp://"):
            link = RadioLink(uri, EMULATED_DONGLE, 80, DEFAULT_DATA_RATE, f"E7E7E7E7{index:02X}")
        if link is not None:
            groups.setdefault(link.dongle, []).append(link)
    traffic = flight_traffic(rate_hz, params)
    return [dongle_budget(dongle, links, traffic, params) for dongle, links in groups.items()]


def _max_rate_hz(links: Sequence[RadioLink], rate_hz: float, params: RadioParams) -> int | None:
    """The highest whole mission rate at or below `rate_hz` at which `links` fit on their dongle (None: not even 1 Hz)."""
    for candidate in range(int(math.floor(rate_hz)), 0, -1):
        if dongle_budget("", links, flight_traffic(candidate, params), params).fits:
            return candidate
    return None


def _max_drones(traffic: DroneTraffic, links: Sequence[RadioLink], params: RadioParams) -> int:
    """How many of these drones one dongle carries at this rate (each further one alternates addresses)."""
    count = 0
    while count < len(links) and dongle_budget("", links[:count + 1], traffic, params).fits:
        count += 1
    return count


def check_radio_budget(uris: Sequence[str], rate_hz: float, params: RadioParams | None = None,
                       emulated_radio: bool = False) -> list[DongleBudget]:
    """The budgets of `uris`, or a ConfigError on --uris naming every over-budget dongle, its numbers and what to change."""
    params = params or load_radio_params()
    budgets = radio_budgets(uris, rate_hz, params, emulated_radio)
    problems = []
    for budget in budgets:
        if budget.fits:
            continue
        remedies = []
        best_rate = _max_rate_hz(budget.links, rate_hz, params)
        if best_rate is not None:
            remedies.append(f"mission.rate_hz <= {best_rate} (the state log follows the rate)")
        per_dongle = _max_drones(budget.traffic, budget.links, params)
        if per_dongle >= 1:
            dongles = math.ceil(len(budget.links) / per_dongle)
            remedies.append(f"{dongles} Crazyradios at this rate, at most {per_dongle} drone(s) each "
                            f"(radio://1/..., radio://2/...)")
        remedies.append("fewer log blocks (a block is one packet per period whatever its variables: "
                        "fewer variables in a block do not help)")
        problems.append(f"\n  {budget.describe()}\n  change one of: {'; '.join(remedies)}")
    if problems:
        raise ConfigError("--uris", None, "over the radio budget, cflib would drop setpoints and log packets:"
                          + "".join(problems))
    return budgets
