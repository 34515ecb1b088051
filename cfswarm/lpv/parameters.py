"""The unicycle's physical constants, scheduling range and loop-shaping weights, read from firmware_params/lpv/."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


from firmware_params import ConfigError, DATA_DIR, is_finite, read_yaml

DEFAULT_UNICYCLE_FILE = DATA_DIR / "lpv" / "unicycle.yaml"


@dataclass(frozen=True)
class UnicycleConstants:
    """Mass m (kg), yaw inertia I_z (kg m^2) and handle-point distance d (m) of the dynamic unicycle (3.1)-(3.2)."""

    mass_kg: float
    yaw_inertia_kg_m2: float
    handle_distance_m: float


@dataclass(frozen=True)
class FirstOrderWeight:
    """A first-order shaping filter, (a s + b)/(s + c) in continuous time or (b0 + b1 z^-1)/(1 + a1 z^-1) in discrete time."""

    numerator: tuple[float, float]  # (a, b) or (b0, b1)
    denominator: tuple[float, float]  # (1, c) or (1, a1)
    discrete: bool


@dataclass(frozen=True)
class UnicycleDesign:
    """Everything the unicycle's LPV tracking-loop synthesis needs, with the thesis's reported gammas."""

    constants: UnicycleConstants
    rho_min: float
    rho_max: float
    rate_bound: float
    grid_points: int
    x_basis_degree: int
    y_basis_degree: int
    gamma_backoff: float
    ct_thesis_gamma: float
    w_s: FirstOrderWeight
    w_ks: FirstOrderWeight
    controller_sample_time_s: float
    dt_thesis_gamma: float
    dt_constants: UnicycleConstants  # section 4.4's agents: the constants above with their own handle distance
    sample_time_s: float
    w_t: FirstOrderWeight
    w_ut: FirstOrderWeight
    source: str


def design_number(table: object, key: str, source: Path, where: str, positive: bool = False) -> float:
    """table[key] of a design file as a float: finite (and > 0 if `positive`), else a ConfigError naming where.key."""
    value = table.get(key) if isinstance(table, dict) else None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
        raise ConfigError(source, f"{where}.{key}", f"must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(source, f"{where}.{key}", f"must be positive, got {value!r}")
    return float(value)


def load_unicycle_design(path: str | Path | None = None) -> UnicycleDesign:
    """Read and check the unicycle design file (default firmware_params/lpv/unicycle.yaml)."""
    path = Path(path) if path is not None else DEFAULT_UNICYCLE_FILE
    data = read_yaml(path, "unicycle design file")
    if not isinstance(data, dict):
        raise ConfigError(path, None, "expected tables unicycle, scheduling, continuous_time, discrete_time")
    for table in ("unicycle", "scheduling", "continuous_time", "discrete_time"):
        if not isinstance(data.get(table), dict):
            raise ConfigError(path, table, "missing table")
    uni, sched, ct, dt = data["unicycle"], data["scheduling"], data["continuous_time"], data["discrete_time"]
    constants = UnicycleConstants(
        mass_kg=design_number(uni, "mass_kg", path, "unicycle", positive=True),
        yaw_inertia_kg_m2=design_number(uni, "yaw_inertia_kg_m2", path, "unicycle", positive=True),
        handle_distance_m=design_number(uni, "handle_distance_m", path, "unicycle", positive=True),
    )
    rho_min = design_number(sched, "rho_min", path, "scheduling")
    rho_max = design_number(sched, "rho_max", path, "scheduling")
    if rho_max <= rho_min:
        raise ConfigError(path, "scheduling.rho_max", f"must exceed rho_min ({rho_min})")
    grid_points = sched.get("grid_points")
    if isinstance(grid_points, bool) or not isinstance(grid_points, int) or grid_points < 2:
        raise ConfigError(path, "scheduling.grid_points", f"must be an integer >= 2, got {grid_points!r}")
    degrees = {}
    for key in ("x_basis_degree", "y_basis_degree"):
        degree = sched.get(key)
        if isinstance(degree, bool) or not isinstance(degree, int) or degree < 0:
            raise ConfigError(path, f"scheduling.{key}", f"must be an integer >= 0, got {degree!r}")
        degrees[key] = degree
    backoff = design_number(sched, "gamma_backoff", path, "scheduling")
    if backoff < 1.0:
        raise ConfigError(path, "scheduling.gamma_backoff", f"must be >= 1, got {backoff}")

    def ct_weight(key: str) -> FirstOrderWeight:
        table = ct.get(key)
        where = f"continuous_time.{key}"
        a, b = design_number(table, "a", path, where), design_number(table, "b", path, where)
        c = design_number(table, "c", path, where, positive=True)
        return FirstOrderWeight((a, b), (1.0, c), discrete=False)

    def dt_weight(key: str) -> FirstOrderWeight:
        table = dt.get(key)
        where = f"discrete_time.{key}"
        b0, b1, a1 = (design_number(table, k, path, where) for k in ("b0", "b1", "a1"))
        if abs(a1) >= 1.0:
            raise ConfigError(path, f"{where}.a1", f"the filter pole -a1 must lie inside the unit circle, got {a1}")
        return FirstOrderWeight((b0, b1), (1.0, a1), discrete=True)

    return UnicycleDesign(
        constants=constants,
        rho_min=rho_min,
        rho_max=rho_max,
        rate_bound=design_number(sched, "rate_bound", path, "scheduling", positive=True),
        grid_points=grid_points,
        x_basis_degree=degrees["x_basis_degree"],
        y_basis_degree=degrees["y_basis_degree"],
        gamma_backoff=backoff,
        ct_thesis_gamma=design_number(ct, "thesis_gamma", path, "continuous_time", positive=True),
        w_s=ct_weight("w_s"),
        w_ks=ct_weight("w_ks"),
        controller_sample_time_s=design_number(uni, "controller_sample_time_s", path, "unicycle", positive=True),
        dt_thesis_gamma=design_number(dt, "thesis_gamma", path, "discrete_time", positive=True),
        dt_constants=UnicycleConstants(
            constants.mass_kg, constants.yaw_inertia_kg_m2,
            design_number(dt, "handle_distance_m", path, "discrete_time", positive=True),
        ),
        sample_time_s=design_number(dt, "sample_time_s", path, "discrete_time", positive=True),
        w_t=dt_weight("w_t"),
        w_ut=dt_weight("w_ut"),
        source=str(path),
    )
