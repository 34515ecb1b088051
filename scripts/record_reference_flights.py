"""Re-record the reference flights that CI replays with `cfswarm replay --check` (tests/data/flights/).

Run this only when a change is *meant* to alter the flocking layer's references: the replay
test then fails on every old record, showing the first tick, agent and column that changed.
Re-record, look at the new summaries this script prints, and commit the new records with a
message saying why the behaviour changed:

    python scripts/record_reference_flights.py
"""

from __future__ import annotations

import argparse
import copy
import tomllib
from pathlib import Path

from cfswarm.mission import BUILTIN_DIR, parse_mission
from cfswarm.record import read
from cfswarm.replay import record_summary
from cfswarm.simulated_flight import fly_simulated

OUT_DIR = Path(__file__).resolve().parent.parent / "tests" / "data" / "flights"
FOUR_STARTS = [[3.1, 2.0], [1.05, 2.4], [2.65, 1.22], [1.4, 1.0]]

# name -> (built-in mission, [sim.faults] table, agents or None for the mission's own)
FLIGHTS = {
    "source-seeking": ("source-seeking", {}, None),
    "level-monitoring": ("level-monitoring", {}, None),
    "level-tracking": ("level-tracking", {}, None),
    "level-tracking-3d": ("level-tracking-3d", {}, None),  # the 3-D fit and references, replayed
    "source-seeking-loss-30": ("source-seeking", {"setpoint_loss": 0.3, "telemetry_loss": 0.3}, None),
    "source-seeking-lps-outage": ("source-seeking", {"lps_outages": [[10.0, 12.0]], "lps_outlier_rate": 0.05}, None),
    "source-seeking-drone-lost": ("source-seeking", {"drone_lost": [{"agent": 3, "t": 12.0, "kind": "link"}]}, FOUR_STARTS),
}


def reference_mission(name: str) -> dict:
    """The raw mission of one reference flight: the built-in one, shortened, on simulated Crazyflies."""
    base, faults, agents = FLIGHTS[name]
    raw = tomllib.loads((BUILTIN_DIR / f"{base}.toml").read_text())
    raw = copy.deepcopy(raw)
    raw["mission"]["takeoff_hold_s"] = 6.0
    raw["mission"]["duration_s"] = 20.0
    raw["sim"] = {"agent_model": "crazyflie", "seed": 11, "faults": faults}
    if agents is not None:
        raw["agents"] = [{"start": start} for start in agents]
    return raw


def record(name: str, out_dir: Path) -> Path:
    path = out_dir / f"{name}.arrows"
    fly_simulated(parse_mission(reference_mission(name), name, name, None), path)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description="Re-record the reference flights replayed in CI.")
    parser.add_argument("names", nargs="*", choices=[[], *FLIGHTS], help="flights to re-record (default: all)")
    parser.add_argument("--out", type=Path, default=OUT_DIR)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.names or FLIGHTS:
        path = record(name, args.out)
        print(record_summary(read(path), str(path)), flush=True)


if __name__ == "__main__":
    main()
