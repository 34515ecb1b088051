"""Parameter files in cflib's persistent-param YAML format (what cfclient exports)."""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np

from firmware_params.anchors import LOCO_MODE_PARAM, AnchorLayout
from firmware_params.errors import ConfigError, DATA_DIR, is_finite, read_tagged_yaml
from firmware_params.param_table import ParamSpec, load_param_table

DEFAULT_FLIGHT_PARAMS = DATA_DIR / "flight.yaml"
ENTRY_FIELDS = {"is_stored", "default_value", "stored_value"}
# stabilizer.estimator 2 is the extended Kalman filter, the only one that fuses LPS; 0 (auto) picks the
# complementary filter when written, 1 is the complementary filter ([FW] stabilizer.c, locodeck.c; crazyflie-facts C).
KALMAN_ESTIMATOR = 2
# stabilizer.controller: 0 auto (resolves to PID), 1 PID, 2 Mellinger; 3-5 (INDI, Brescianini, Lee) exist in
# the firmware but are not modelled ([FW] stabilizer.c, controller/controller.c; crazyflie-facts D).
CONTROLLER_AUTO = 0
CONTROLLER_PID = 1
CONTROLLER_MELLINGER = 2


def load_param_file(path: str | Path | None = None) -> dict[str, float]:
    """Read `group.name -> value` from a persistent_param_state file (stored value if stored, else default)."""
    path = Path(path) if path is not None else DEFAULT_FLIGHT_PARAMS
    data = read_tagged_yaml(path, "param file", "persistent_param_state")
    params = data.get("params") or {}
    if not isinstance(params, dict):
        raise ConfigError(path, "params", "must map 'group.name' to {is_stored, default_value, stored_value}")
    values: dict[str, float] = {}
    for name, entry in params.items():
        if not isinstance(name, str) or name.count(".") != 1 or not all(name.split(".")):
            raise ConfigError(path, f"params.{name}", "param names are 'group.name'")
        if not isinstance(entry, dict):
            raise ConfigError(path, f"params.{name}", "expected {is_stored, default_value, stored_value}")
        unknown = sorted(set(entry) - ENTRY_FIELDS)
        if unknown:
            raise ConfigError(path, f"params.{name}.{unknown[0]}",
                              f"unknown field (a param entry has {', '.join(sorted(ENTRY_FIELDS))})")
        stored = entry.get("is_stored", False)
        if not isinstance(stored, bool):
            raise ConfigError(path, f"params.{name}.is_stored", "must be true or false")
        key = "stored_value" if stored else "default_value"
        value = entry.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"params.{name}.{key}", f"must be a number, got {value!r}")
        if not is_finite(value):
            raise ConfigError(path, f"params.{name}.{key}", "must be finite")
        values[name] = value
    return values


def check_params_against_firmware(values: dict[str, float], source: str | Path,
                                  table: tuple[ParamSpec, ...] | None = None) -> None:
    """Refuse params the firmware does not have, read-only ones, and values their type cannot hold."""
    specs = {spec.full_name: spec for spec in (table if table is not None else load_param_table())}
    for name, value in values.items():
        spec = specs.get(name)
        if spec is None:
            close = difflib.get_close_matches(name, specs, n=3)
            hint = f" (did you mean {' or '.join(close)}?)" if close else ""
            raise ConfigError(source, f"params.{name}", f"the firmware has no such param{hint}; check the spelling or remove it")
        if spec.readonly:
            raise ConfigError(source, f"params.{name}", "is read-only in the firmware and cannot be written; "
                                                        "remove it from the param file")
        if spec.is_float:
            largest = float(np.finfo(np.dtype(spec.struct_format)).max)
            if abs(value) > largest:
                raise ConfigError(source, f"params.{name}", f"{value!r} does not fit its float type "
                                                            f"(|value| <= {largest:.7g}); check the units")
        else:
            if value != int(value):
                raise ConfigError(source, f"params.{name}", f"is an integer param, got {value!r}; give a whole number")
            bits = {"<B": 8, "<H": 16, "<L": 32, "<Q": 64, "<b": 8, "<h": 16, "<i": 32, "<q": 64}[spec.struct_format]
            signed = spec.struct_format[1].islower()
            low, high = (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1) if signed else (0, 2**bits - 1)
            if not low <= value <= high:
                raise ConfigError(source, f"params.{name}", f"{value!r} does not fit its type; give a value in {low}..{high}")


def check_params_against_anchors(values: dict[str, float], source: str | Path, anchors: AnchorLayout) -> None:
    """Refuse params that cannot fly on the LPS: an estimator that ignores it, or a loco.mode that contradicts
    the anchor file's mode (the tag would listen for the wrong protocol)."""
    estimator = values.get("stabilizer.estimator")
    if estimator is not None and estimator != KALMAN_ESTIMATOR:
        raise ConfigError(source, "params.stabilizer.estimator",
                          f"{estimator!r} is not the Kalman filter ({KALMAN_ESTIMATOR}), the only estimator that uses the "
                          f"Loco Positioning System: the drone would fly blind; set it to {KALMAN_ESTIMATOR}")
    mode = values.get("loco.mode")
    if mode is None or mode == 0:
        return
    expected = LOCO_MODE_PARAM[anchors.mode]
    if mode != expected:
        names = {code: name for name, code in LOCO_MODE_PARAM.items()}
        raise ConfigError(source, "params.loco.mode",
                          f"{mode!r} ({names.get(int(mode), 'no such mode')}) contradicts the anchors of {anchors.source}, "
                          f"which run {anchors.mode}; set loco.mode to {expected} or 0 (auto)")
