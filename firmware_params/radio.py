"""What one Crazyradio PA carries (radio.yaml): read by the ground station's radio budget and by the emulated dongle.

Figures and their sources are in firmware_params/radio.yaml; cfswarm.radio_budget checks a flight
against them before connecting, sim.radio_capacity spends them datagram by datagram.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from firmware_params.errors import ConfigError, DATA_DIR, is_finite, read_tagged_yaml

DEFAULT_RADIO_PARAMS = DATA_DIR / "radio.yaml"


@dataclass(frozen=True)
class RadioParams:
    """What one Crazyradio PA carries (radio.yaml): exchange time, cost of a setting change, usable share, ping rate."""

    exchange_s: float
    setting_change_s: float
    usable_fraction: float
    ping_hz: float


def load_radio_params(path: str | Path | None = None) -> RadioParams:
    """Read and check radio.yaml (or `path`)."""
    path = Path(path) if path is not None else DEFAULT_RADIO_PARAMS
    data = read_tagged_yaml(path, "radio budget file", "crazyradio_budget")
    keys = ("exchange_s", "setting_change_s", "usable_fraction", "ping_hz")
    unknown = set(data) - {"type", "version", *keys}
    if unknown:
        raise ConfigError(path, sorted(unknown)[0], f"unknown key (expected {', '.join(keys)})")
    values = {}
    for key in keys:
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value) or value <= 0:
            raise ConfigError(path, key, f"must be a positive number, got {value!r}")
        values[key] = float(value)
    if values["usable_fraction"] > 1.0:
        raise ConfigError(path, "usable_fraction", f"is a share of the capacity, at most 1; got {values['usable_fraction']}")
    if values["exchange_s"] > 1.0 or values["setting_change_s"] > 1.0:
        raise ConfigError(path, "exchange_s", "times are in seconds (a USB exchange takes about a millisecond)")
    return RadioParams(**values)
