"""The Hippocampus AUV's parameters (Table 3.1), its LPV scheduling grids and S/KS weights, read from firmware_params/lpv/auv.yaml."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfswarm.lpv.parameters import FirstOrderWeight, design_number
from firmware_params import ConfigError, DATA_DIR, is_finite, read_yaml

DEFAULT_AUV_FILE = DATA_DIR / "lpv" / "auv.yaml"
INNER_PARAMETERS = ("pitch_rad", "roll_rate_rad_s", "pitch_rate_rad_s", "yaw_rate_rad_s")  # rho_in of (3.15)
OUTER_PARAMETERS = ("pitch_rad", "yaw_rad", "surge_m_s", "sway_m_s", "heave_m_s")  # rho_out of (3.14)
MAX_GRID_POINTS = 9  # per parameter: a denser grid multiplies the LMIs past what a synthesis can hold


@dataclass(frozen=True)
class AuvConstants:
    """The nonlinear model (3.13)'s constants: rigid-body and added mass, quadratic damping, buoyancy offset z_g.

    Vectors are per body axis (x, y, z); hydrodynamic derivatives keep their negative sign (Table 3.1).
    """

    mass_kg: float
    inertia_kg_m2: np.ndarray  # (3,) I_x, I_y, I_z
    added_mass_kg: np.ndarray  # (3,) X_vdot, Y_vdot, Z_vdot
    added_inertia_kg_m2: np.ndarray  # (3,) K_wdot, M_wdot, N_wdot
    damping_kg_per_m: np.ndarray  # (3,) X_|v|, Y_|v|, Z_|v|
    angular_damping_kg_m2: np.ndarray  # (3,) K_|w|, M_|w|, N_|w|
    buoyancy_offset_m: float
    gravity_m_s2: float

    @property
    def translational_mass(self) -> np.ndarray:
        """(3,) m - X_vdot, m - Y_vdot, m - Z_vdot: the diagonal of M's translational block."""
        return self.mass_kg - self.added_mass_kg

    @property
    def rotational_inertia(self) -> np.ndarray:
        """(3,) I_x - K_wdot, I_y - M_wdot, I_z - N_wdot: the diagonal of M's rotational block."""
        return self.inertia_kg_m2 - self.added_inertia_kg_m2

    @property
    def restoring_moment(self) -> float:
        """z_g m g (N m): the buoyancy couple per unit sine of roll or pitch (the hydrostatic load G of (3.13))."""
        return self.buoyancy_offset_m * self.mass_kg * self.gravity_m_s2


@dataclass(frozen=True)
class ParameterGrid:
    """A tensor grid over several scheduling parameters: names (k,), the grid values on each axis."""

    names: tuple[str, ...]
    axes: tuple[np.ndarray, ...]

    @property
    def low(self) -> np.ndarray:
        return np.array([axis[0] for axis in self.axes])

    @property
    def high(self) -> np.ndarray:
        return np.array([axis[-1] for axis in self.axes])

    def points(self) -> np.ndarray:
        """(G, k) every grid point, the last parameter varying fastest."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    def weights(self, rho: np.ndarray) -> np.ndarray:
        """(K, G) multilinear interpolation weights of rho (K, k), clipped to the grid, in the order of `points`."""
        rho = np.atleast_2d(np.asarray(rho, dtype=float))
        count = rho.shape[0]
        rows = np.arange(count)
        weights = np.ones((count, 1))
        for j, axis in enumerate(self.axes):
            value = np.minimum(np.maximum(rho[:, j], axis[0]), axis[-1])
            upper = np.minimum(np.maximum(np.searchsorted(axis, value, side="right"), 1), axis.size - 1)
            below = axis[upper - 1]
            share = (value - below) / (axis[upper] - below)
            one_axis = np.zeros((count, axis.size))
            one_axis[rows, upper - 1] = 1.0 - share
            one_axis[rows, upper] += share
            weights = (weights[:, :, None] * one_axis[:, None, :]).reshape(count, -1)
        return weights


@dataclass(frozen=True)
class LoopDesign:
    """One loop of the cascade (Figure 3.12): its scheduling grid, S/KS weights and the thesis's figures."""

    grid: ParameterGrid
    w_s: FirstOrderWeight
    w_ks: FirstOrderWeight
    thesis_gamma: float
    thesis_bandwidth_rad_s: float
    pole_cap_rad_s: float  # weight poles above it are moved down to it for the solver (auv_design.solvable_weight)


@dataclass(frozen=True)
class AuvDesign:
    """Everything the AUV's cascaded LPV design and its simulation need."""

    constants: AuvConstants
    max_surge_speed_m_s: float
    controller_sample_time_s: float
    inner: LoopDesign
    outer: LoopDesign
    source: str


def _triple(table: dict, key: str, source: Path, negative: bool) -> np.ndarray:
    value = table.get(key)
    ok = isinstance(value, list) and len(value) == 3 and all(
        not isinstance(v, bool) and isinstance(v, (int, float)) and is_finite(v) for v in value
    )
    if not ok:
        raise ConfigError(source, f"vehicle.{key}", f"must be a list of 3 finite numbers (x, y, z axes), got {value!r}")
    array = np.array(value, dtype=float)
    if negative and np.any(array >= 0):
        raise ConfigError(source, f"vehicle.{key}", f"hydrodynamic derivatives are negative (Table 3.1), got {value!r}")
    if not negative and np.any(array <= 0):
        raise ConfigError(source, f"vehicle.{key}", f"must be positive, got {value!r}")
    return array


def _table(data: object, key: str, source: Path) -> dict:
    value = data.get(key) if isinstance(data, dict) else None
    if not isinstance(value, dict):
        raise ConfigError(source, key, "missing table")
    return value


def _weight(loop: dict, key: str, source: Path, where: str) -> FirstOrderWeight:
    table = _table(loop, key, source)
    gain = design_number(table, "gain", source, f"{where}.{key}", positive=True)
    zero = design_number(table, "zero", source, f"{where}.{key}", positive=True)
    pole = design_number(table, "pole", source, f"{where}.{key}", positive=True)
    return FirstOrderWeight((gain, gain * zero), (1.0, pole), discrete=False)


def _grid(loop: dict, names: tuple[str, ...], source: Path, where: str) -> ParameterGrid:
    table = _table(loop, "scheduling", source)
    unknown = sorted(set(table) - set(names), key=str)
    if unknown:
        raise ConfigError(source, f"{where}.scheduling.{unknown[0]}", f"unknown parameter; expected {', '.join(names)}")
    axes = []
    for name in names:
        entry = _table(table, name, source) if name in table else None
        if entry is None:
            raise ConfigError(source, f"{where}.scheduling.{name}", "missing parameter")
        key = f"{where}.scheduling.{name}"
        low, high = design_number(entry, "low", source, key), design_number(entry, "high", source, key)
        if high <= low:
            raise ConfigError(source, f"{key}.high", f"must exceed low ({low})")
        points = entry.get("points")
        if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= MAX_GRID_POINTS:
            raise ConfigError(source, f"{key}.points", f"must be an integer from 2 to {MAX_GRID_POINTS}, got {points!r}")
        axes.append(np.linspace(low, high, points))
    return ParameterGrid(names, tuple(axes))


def _loop(data: dict, where: str, names: tuple[str, ...], source: Path) -> LoopDesign:
    loop = _table(data, where, source)
    return LoopDesign(
        grid=_grid(loop, names, source, where),
        w_s=_weight(loop, "w_s", source, where),
        w_ks=_weight(loop, "w_ks", source, where),
        thesis_gamma=design_number(loop, "thesis_gamma", source, where, positive=True),
        thesis_bandwidth_rad_s=design_number(loop, "thesis_bandwidth_rad_s", source, where, positive=True),
        pole_cap_rad_s=design_number(loop, "solver_pole_cap_rad_s", source, where, positive=True),
    )


def load_auv_design(path: str | Path | None = None) -> AuvDesign:
    """Read and check the AUV design file (default firmware_params/lpv/auv.yaml)."""
    path = Path(path) if path is not None else DEFAULT_AUV_FILE
    data = read_yaml(path, "AUV design file")
    if not isinstance(data, dict):
        raise ConfigError(path, None, "expected tables vehicle, inner, outer")
    vehicle = _table(data, "vehicle", path)
    constants = AuvConstants(
        mass_kg=design_number(vehicle, "mass_kg", path, "vehicle", positive=True),
        inertia_kg_m2=_triple(vehicle, "inertia_kg_m2", path, negative=False),
        added_mass_kg=_triple(vehicle, "added_mass_kg", path, negative=True),
        added_inertia_kg_m2=_triple(vehicle, "added_inertia_kg_m2", path, negative=True),
        damping_kg_per_m=_triple(vehicle, "damping_kg_per_m", path, negative=True),
        angular_damping_kg_m2=_triple(vehicle, "angular_damping_kg_m2", path, negative=True),
        buoyancy_offset_m=design_number(vehicle, "buoyancy_offset_m", path, "vehicle", positive=True),
        gravity_m_s2=design_number(vehicle, "gravity_m_s2", path, "vehicle", positive=True),
    )
    return AuvDesign(
        constants=constants,
        max_surge_speed_m_s=design_number(vehicle, "max_surge_speed_m_s", path, "vehicle", positive=True),
        controller_sample_time_s=design_number(vehicle, "controller_sample_time_s", path, "vehicle", positive=True),
        inner=_loop(data, "inner", INNER_PARAMETERS, path),
        outer=_loop(data, "outer", OUTER_PARAMETERS, path),
        source=str(path),
    )
