"""Benchmark: a fast simulated mission with and without `--viz FILE.rrd`, measured in the same run.

Flies the source-seeking mission with N drones (default 10) at 50 Hz as fast as the machine
allows, alternately without and with the Rerun recording attached, and prints the best wall
time of each and their ratio (the issue's budget: at most 2x). Also prints the recording's size.

    python scripts/bench_viz.py [--agents 10] [--flock-s 20] [--repeats 3] [--agent-model point_mass]
"""

from __future__ import annotations

import argparse
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np

from cfswarm.mission import BUILTIN_DIR, Mission, parse_mission
from cfswarm.record import Recorder, read
from cfswarm.runner import MissionRunner
from cfswarm.viz.flight_view import RerunViz
from firmware_params import load_anchors
from sim import open_sim_transport


def bench_mission(n_agents: int, flock_s: float, agent_model: str) -> Mission:
    """The source-seeking mission with n_agents starting on a grid over the arena, 3 s takeoff hold."""
    raw = tomllib.loads((BUILTIN_DIR / "source-seeking.toml").read_text())
    raw["mission"].update(duration_s=flock_s, takeoff_hold_s=3.0)
    raw["sim"]["agent_model"] = agent_model
    columns = int(np.ceil(np.sqrt(n_agents * 4.0 / 3.0)))
    rows = int(np.ceil(n_agents / columns))
    xs, ys = np.linspace(0.5, 3.5, columns), np.linspace(0.5, 2.5, rows)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)[:n_agents]
    raw["agents"] = [{"start": [float(x), float(y)]} for x, y in grid]
    return parse_mission(raw, "bench_viz", "source-seeking", None)


def fly_once(mission: Mission, record: Path, rrd: Path | None) -> tuple[float, float, int]:
    """Wall and CPU time (s, CPU of every thread of this process, Rerun's encoder threads included) of one
    whole mission recorded to `record` (as `cfswarm fly` always records), with the visualization writing
    rrd when given; and the number of ticks flown."""
    anchors = load_anchors(mission.anchors_file)
    transport = open_sim_transport(mission.sim, mission.starts, anchors, realtime=False)
    start, start_cpu = time.perf_counter(), time.process_time()
    recorder = Recorder(record, mission.raw, mission.sim.seed, overwrite=True)  # the same file every repeat
    viz = None
    if rrd is not None:
        viz = RerunViz(
            str(rrd), n_agents=mission.n_agents, arena_min=mission.arena_min, arena_max=mission.arena_max,
            anchors=anchors, field=mission.field, psi_ref=mission.psi_ref, sources=mission.field.sources(),
            mission_name=mission.name, simulated=True,
        )
    result = MissionRunner(mission, transport, recorder, viz, out=None).run()
    recorder.close()
    if viz is not None:
        viz.close()
    elapsed, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    if not result.completed:
        raise SystemExit(f"the benchmark mission did not complete ({result.abort_reason}); fix the mission first")
    return elapsed, cpu, read(record).num_rows // mission.n_agents


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=10)
    parser.add_argument("--flock-s", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--agent-model", default="point_mass")
    args = parser.parse_args()
    mission = bench_mission(args.agents, args.flock_s, args.agent_model)
    runs: dict[bool, list[tuple[float, float]]] = {False: [], True: []}
    with tempfile.TemporaryDirectory() as folder:
        rrd, record = Path(folder) / "bench.rrd", Path(folder) / "bench.arrows"
        for _ in range(args.repeats):  # alternate, so both see the same machine load
            for with_viz in (False, True):
                wall, cpu, ticks = fly_once(mission, record, rrd if with_viz else None)
                runs[with_viz].append((wall, cpu))
        size_mb = rrd.stat().st_size / 1e6
    best = {key: np.min(np.array(values), axis=0) for key, values in runs.items()}  # (wall, cpu) each
    print(f"mission: {mission.name}, {args.agents} {args.agent_model} drones, {ticks} ticks at {mission.rate_hz:.0f} Hz, "
          f"best of {args.repeats}")
    for label, key in (("without --viz      ", False), ("with --viz FILE.rrd", True)):
        wall, cpu = best[key]
        print(f"{label}: wall {wall:7.3f} s ({wall / ticks * 1e6:7.1f} us/tick)   cpu {cpu:7.3f} s")
    print(f"recording: {size_mb:.1f} MB")
    print(f"ratio with/without: wall {best[True][0] / best[False][0]:.2f}x, cpu {best[True][1] / best[False][1]:.2f}x "
          "(budget 2x)")

if __name__ == "__main__":
    main()
