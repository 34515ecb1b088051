"""The simulated drones' param store: the firmware param table as one value array per param over drones.

Values are stored as the firmware stores them (integers wrap to their C type, floats round to
float32), so what cflib reads back matches a real Crazyflie. Writes notify listeners at once,
which is how a gain write reaches the controller on the next tick.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from firmware_params import ParamSpec
from firmware_params.firmware_toc import load_firmware_toc

_NUMPY_TYPES = {
    "<B": np.uint8, "<H": np.uint16, "<L": np.uint32, "<Q": np.uint64,
    "<b": np.int8, "<h": np.int16, "<i": np.int32, "<q": np.int64,
    "<e": np.float16, "<f": np.float32, "<d": np.float64,
}

ParamListener = Callable[[int, float], None]


class ParamError(KeyError):
    """A param write or read the firmware would refuse: unknown name, read-only, or not persistent."""

    def __str__(self) -> str:
        return str(self.args[0])


class KernelParams(NamedTuple):
    """The param table (N, P) and the columns of the params the compiled kernels read."""

    values: np.ndarray
    stop: int  # stabilizer.stop
    tumble_check: int  # supervisor.tmblChckEn
    landed_timeout: int  # supervisor.landedTimeout, ms
    loco_mode: int  # loco.mode
    pid_gains: np.ndarray  # (G,) the columns of the PID's gain params
    mellinger_gains: np.ndarray  # (M,) the columns of the Mellinger controller's params


class ParamStore:
    """Param values of n drones; `values[:, index(name)]` is one param over all drones (N,)."""

    def __init__(self, n: int, table: tuple[ParamSpec, ...] | None = None, core: frozenset[str] = frozenset()):
        """n drones' params: `table` in TOC order (default: the firmware's whole param TOC), `core` the PARAM_CORE names."""
        if table is None:
            toc = load_firmware_toc().params
            table, core = tuple(entry.spec for entry in toc), frozenset(e.spec.full_name for e in toc if e.core)
        self.table = table
        self.core = core
        self.n = n
        self._index = {spec.full_name: k for k, spec in enumerate(self.table)}
        self.defaults = np.array([self._stored_as(spec, spec.default) for spec in self.table], dtype=float)
        self.values = np.tile(self.defaults, (n, 1))  # (N, P)
        self._persisted: list[dict[str, float]] = [dict() for _ in range(n)]
        self._listeners: dict[str, list[ParamListener]] = {}

    def kernel_params(self, pid_gains: Sequence[str], mellinger_gains: Sequence[str]) -> KernelParams:
        """The table and the columns the kernels read, with the controllers' gain params in the given orders."""
        return KernelParams(
            self.values, self.index("stabilizer.stop"), self.index("supervisor.tmblChckEn"),
            self.index("supervisor.landedTimeout"), self.index("loco.mode"),
            np.array([self.index(name) for name in pid_gains], dtype=np.int64),
            np.array([self.index(name) for name in mellinger_gains], dtype=np.int64),
        )

    def names(self) -> list[str]:
        """All param names in TOC order, as `group.name`."""
        return [spec.full_name for spec in self.table]

    def is_core(self, name: str) -> bool:
        """Whether `name` is a core param (PARAM_CORE, bit 0x20 of its TOC type): part of the firmware's stable API."""
        return name in self.core

    def spec(self, name: str) -> ParamSpec:
        """The table entry of `name` (type code, readonly, persistent, default, source)."""
        return self.table[self.index(name)]

    def index(self, name: str) -> int:
        """Column of `name` in `values`; ParamError naming it when the firmware has no such param."""
        try:
            return self._index[name]
        except KeyError:
            raise ParamError(
                f"the Crazyflie has no param {name!r}; check the spelling (group.name) against firmware_params/firmware_toc.yaml"
            ) from None

    def column(self, name: str) -> np.ndarray:
        """(N,) current values of one param over all drones (a view; do not write to it)."""
        return self.values[:, self.index(name)]

    def get(self, i: int, name: str) -> float:
        """Drone i's value of `name` (an int for integer params, a float otherwise)."""
        spec = self.spec(name)
        value = self.values[i, self._index[name]]
        return float(value) if spec.is_float else int(value)

    def set(self, i: int, name: str, value: float) -> float:
        """Write `name` on drone i as the firmware would and notify listeners; returns the stored value."""
        spec = self.spec(name)
        if spec.readonly:
            raise ParamError(f"param {name} is read-only on the Crazyflie; it cannot be written")
        return self._write(i, spec, value)

    def set_internal(self, i: int, name: str, value: float) -> None:
        """The firmware itself changing a param (no read-only check, no listeners), e.g. resetEstimation back to 0."""
        spec = self.spec(name)
        self.values[i, self._index[name]] = self._stored_as(spec, value)

    def on_write(self, name: str, listener: ParamListener) -> None:
        """Call listener(i, stored_value) after every write of `name`."""
        self.spec(name)
        self._listeners.setdefault(name, []).append(listener)

    def persistent_store(self, i: int, name: str) -> bool:
        """Store drone i's current value of a persistent param, as if to its EEPROM; True on success."""
        spec = self._persistent_spec(name)
        self._persisted[i][spec.full_name] = self.get(i, name)
        return True

    def persistent_get_state(self, i: int, name: str) -> tuple[bool, float, float | None]:
        """(is_stored, default_value, stored_value or None) of a persistent param on drone i."""
        spec = self._persistent_spec(name)
        default = float(spec.default) if spec.is_float else int(spec.default)
        stored = self._persisted[i].get(spec.full_name)
        return stored is not None, default, stored

    def persistent_clear(self, i: int, name: str) -> bool:
        """Forget drone i's stored value of a persistent param; True on success."""
        spec = self._persistent_spec(name)
        self._persisted[i].pop(spec.full_name, None)
        return True

    def _persistent_spec(self, name: str) -> ParamSpec:
        spec = self.spec(name)
        if not spec.persistent:
            raise ParamError(f"param {name} is not persistent on the Crazyflie; only persistent params can be stored")
        return spec

    def _write(self, i: int, spec: ParamSpec, value: float) -> float:
        stored = self._stored_as(spec, value)
        self.values[i, self._index[spec.full_name]] = stored
        for listener in self._listeners.get(spec.full_name, ()):
            listener(i, stored)
        return stored

    @staticmethod
    def _stored_as(spec: ParamSpec, value: float) -> float:
        """The value as the firmware's C variable holds it: wrapped integer or rounded float."""
        dtype = _NUMPY_TYPES[spec.struct_format]
        if spec.is_float:
            return float(dtype(value))
        bits = np.dtype(dtype).itemsize * 8
        integer = int(value) % (1 << bits)
        if np.issubdtype(dtype, np.signedinteger) and integer >= 1 << (bits - 1):
            integer -= 1 << bits
        return float(integer)
