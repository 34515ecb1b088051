"""The mission file's [sim] table as a validated value: which agent model, seed, noise, faults and peer radio."""

from __future__ import annotations

from dataclasses import dataclass, field

# The peer radio's defaults: the public figures behind them are in cfswarm/peer_radio.py's docstring.
DEFAULT_RATE_HZ = 10.0  # ASSUMPTION, no published figure: 10 broadcasts/s per drone, 16 bytes each; three
# drones then send 30 packets/s, a small share of the air time the advised rate_limit=100 leaves for P2P
DEFAULT_LATENCY_S = 0.02  # ASSUMPTION from the nearest measurement: a packet is < 1 ms on air at 2 Mbit/s;
# the STM32 -> nRF51 UART -> air -> nRF51 -> STM32 path is the one a CRTP echo takes, < 10 ms expected
# (crazyflie-firmware #435); 20 ms is one control tick at 50 Hz, the 80-90 ms echo outliers are not modelled
DEFAULT_LOSS = 0.1  # ASSUMPTION, no published figure: unacknowledged broadcasts on a channel shared with the
# Crazyradio's 100 Hz polling and the other drones' unsynchronised broadcasts (the DTR docs: collisions lose
# packets); 10 % per packet and receiver, independent


@dataclass(frozen=True)
class PeerRadioConfig:
    """`[sim.peer_radio]`: broadcasts per second per agent, delivery latency (s), loss per packet and receiver.

    `seed` is the mission's seed (sim.seed); the channel draws its losses and broadcast phases from
    SeedSequence([seed, cfswarm.peer_radio.SEED_STREAM]), so a live flight and its replay see the same packets.
    """

    rate_hz: float = DEFAULT_RATE_HZ
    latency_s: float = DEFAULT_LATENCY_S
    loss: float = DEFAULT_LOSS
    seed: int = 1


@dataclass(frozen=True)
class DroneLoss:
    """Drone `agent` (0-based) loses its radio link ("link") or its battery ("power") at flight time t."""

    agent: int
    t: float
    kind: str = "link"


@dataclass(frozen=True)
class FaultPlan:
    """Injected faults (all off by default); times are seconds since the simulation started."""

    setpoint_loss: float = 0.0
    telemetry_loss: float = 0.0
    latency_s: float = 0.0
    lps_outlier_rate: float = 0.0
    lps_outages: tuple[tuple[float, float], ...] = ()
    drone_lost: tuple[DroneLoss, ...] = ()
    battery_start_v: float | None = None
    # What cfswarm doctor finds on a drone before flight (cfswarm.doctor): the release the drones report,
    # no Loco deck fitted (then no anchor is heard), anchors that never transmit, params booting with other values.
    firmware_version: str | None = None
    loco_deck: bool = True
    anchors_silent: tuple[int, ...] = ()
    param_values: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class SimConfig:
    """How the simulated swarm behaves; `seed` seeds the one numpy Generator of the simulation.

    `peer_radio` (None: off) delivers the neighbours' measurements to each agent's gradient fit over
    the Crazyflies' peer-to-peer radio instead of as the ground station holds them (cfswarm.peer_radio).
    """

    agent_model: str = "crazyflie"
    seed: int = 1
    position_noise_m: float = 0.0
    lps_noise: bool = True
    imu_noise: bool = True
    faults: FaultPlan = field(default_factory=FaultPlan)
    peer_radio: PeerRadioConfig | None = None
    radio_budget: bool = False  # fly --uris udp://...: budget the emulated drones as if one Crazyradio served them
