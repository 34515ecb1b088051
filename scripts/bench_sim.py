"""Benchmark of the simulated Crazyflie swarm: real-time factor of the full SIL pipeline, and start-up time.

For each swarm size: 1 kHz physics, the firmware-rate controller, LPS + Kalman filter, and the
flocking filter (cfswarm.flocking_filter, the thesis' source-seeking mission) at 50 Hz through
CrazyflieTransport, recording off, as fast as the machine allows. Printed as ratios measured in
this run: simulated time over wall time (the real-time factor), the share of wall time each
part of the pipeline takes, the cost relative to the point-mass model on the same scenario,
and the start-up time of a fresh process (import, construct, first step; numba's and Python's
bytecode caches warm, median of three), split into what any numba program pays on this machine
(numpy, numba, and numba's first cached call, which also imports scipy.linalg) and the rest.
From 20 drones the simulator runs its lockstep in two threads (sim.lockstep_thread): the 100- and
1000-drone figures need a second idle core. When crazyflow is installed, the same 3-drone
flocking also runs on its simulator and the ratio of the two is printed. Last, Mission IV's ten LPV
unicycles (sim.unicycle) fly the mission through the runner: the simulator's share of the
flight's wall time (target under 10 %), the cost relative to point masses on the same mission,
and one controller sample of the compiled step against the design library's numpy tracking loop
(cfswarm.lpv.unicycle_tracking) on the same swarm. Then twenty LPV AUVs (sim.auv) flock in 3-D as
the drones do: their real-time factor, the simulator's share, and one controller sample of the
compiled cascade against the library's numpy one (cfswarm.lpv.auv_tracking) on the same swarm.

The 3-drone experiment broadcasts every measurement to everyone (communication range inf).
Swarms larger than BROADCAST_LIMIT estimate the field from neighbours within
LARGE_SWARM_COMM_RANGE_M instead, as (5.2) models it: all-pairs estimation is O(N^2) by
definition (half a million pairs at 1000 drones), and no radio reaches a thousand drones at once.

    python scripts/bench_sim.py [--agents 3 100 1000] [--duration 60]
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cfswarm.control_loop import sense_field
from cfswarm.lpv.auv_cache import load_cascade
from cfswarm.lpv.auv_tracking import AuvTrackingLoop
from cfswarm.lpv.controller_cache import load_controller
from cfswarm.lpv.unicycle_tracking import UnicycleTrackingLoop
from cfswarm.flocking_filter import FlockingFilter
from cfswarm.mission import load_mission
from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import References, SwarmState
from firmware_params import load_anchors, load_param_file
from sim.swarm import SPLIT_MIN_DRONES

RATE_HZ = 50.0
SPACING_M = 0.6
TAKEOFF_S = 3.0
TARGETS = {3: 100.0, 100: 20.0, 1000: 1.0}
BROADCAST_LIMIT = 10
LARGE_SWARM_COMM_RANGE_M = 1.5
STARTUP_TARGETS = {3: 1.0, 1000: 5.0}
UNICYCLE_MISSION = "mission-iv-gaussian"
UNICYCLE_SIMULATOR_SHARE_TARGET = 0.10
UNICYCLE_WARM_UP_S = 12.0  # a first, untimed flight: longer than the mission's 10 s success window
UNICYCLE_SAMPLES = 2000  # controller samples timed for the compiled step and for the numpy loop
AUV_AGENTS = 20  # the thesis's Missions I-III
AUV_TICKS = 20  # streamed control ticks timed for each: 0.4 s, less than the watchdog's 0.5 s level-out

STARTUP_SNIPPET = """
import time
t0 = time.perf_counter()
import numpy as np
from cfswarm.sim_config import SimConfig
from sim.crazyflie_transport import CrazyflieTransport
n = {n}
side = int(np.ceil(np.sqrt(n)))
grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n] * {spacing}
transport = CrazyflieTransport(SimConfig(seed=1), np.column_stack([grid, np.zeros(n)]), None, realtime=False)
transport.connect()
transport.advance(0.01)
print(time.perf_counter() - t0)
"""


FLOOR_PROBE = """
import numba


@numba.njit(cache=True)
def one(x):
    return x + 1.0
"""
FLOOR_SNIPPET = """
import sys
import time
t0 = time.perf_counter()
import numpy
sys.path.insert(0, {probe!r})
import numba_floor_probe
numba_floor_probe.one(1.0)
print(time.perf_counter() - t0)
"""


CRAZYFLOW_SNIPPET = """
import sys
sys.path.insert(0, {scripts!r})
import bench_sim
print(bench_sim.fly_crazyflow({n}, {duration}))
"""


def grid_starts(n: int) -> np.ndarray:
    """(N, 3) resting positions on a square grid SPACING_M apart, on the floor."""
    side = int(np.ceil(np.sqrt(n)))
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n] * SPACING_M
    return np.column_stack([grid + 0.5, np.zeros(n)])


def scenario(n: int):
    """The source-seeking mission for n drones: everyone hears everyone up to BROADCAST_LIMIT, else within 1.5 m."""
    mission = load_mission("source-seeking")
    if n <= BROADCAST_LIMIT:
        return mission
    return dataclasses.replace(mission, flocking=dataclasses.replace(mission.flocking, comm_range=LARGE_SWARM_COMM_RANGE_M))


def fly(agent_model: str, n: int, duration_s: float) -> tuple[float, dict[str, float]]:
    """Wall seconds of duration_s simulated flocking with n agents of agent_model, and the per-part split."""
    mission = scenario(n)
    transport = taken_off(agent_model, mission, grid_starts(n))
    try:
        return flock(transport, mission, duration_s)
    finally:
        transport.close()


def taken_off(agent_model: str, mission, starts: np.ndarray):
    """A simulated swarm of agent_model from starts (N, 3), connected, configured and at the mission's height."""
    from sim import open_sim_transport

    transport = open_sim_transport(SimConfig(agent_model=agent_model, seed=1), starts, None, realtime=False)
    transport.connect()
    transport.configure(load_param_file(), load_anchors())
    transport.takeoff(mission.takeoff_height_m, TAKEOFF_S - 1.0)
    transport.advance(TAKEOFF_S)
    return transport


def flock(transport, mission, duration_s: float) -> tuple[float, dict[str, float]]:
    """Time duration_s of flocking at RATE_HZ through transport's states/send/advance; wall seconds and the split."""
    flocking = FlockingFilter(mission.flocking, mission.law, mission.field, mission.takeoff_height_m)
    field_rng = np.random.default_rng(2)
    dt = 1.0 / RATE_HZ
    parts = {"states()": 0.0, "field sensor": 0.0, "flocking filter": 0.0, "send()": 0.0, "advance() (the simulator)": 0.0}
    start = time.perf_counter()
    for _ in range(int(round(duration_s * RATE_HZ))):
        mark = time.perf_counter()
        state = transport.states()
        mark = _lap(parts, "states()", mark)
        psi = sense_field(mission.field, state, field_rng)
        mark = _lap(parts, "field sensor", mark)
        output = flocking.step(dt, SwarmState(state.t, state.positions, state.velocities, state.valid, psi))
        mark = _lap(parts, "flocking filter", mark)
        transport.send(output.references)
        mark = _lap(parts, "send()", mark)
        transport.advance(dt)
        _lap(parts, "advance() (the simulator)", mark)
    return time.perf_counter() - start, parts


def crazyflow_seconds(n: int, duration_s: float) -> float | None:
    """fly_crazyflow in a fresh interpreter, or None when crazyflow is not installed.

    crazyflow needs SCIPY_ARRAY_API=1 set before scipy is first imported, so it cannot run in
    this process.
    """
    if importlib.util.find_spec("crazyflow") is None:
        return None
    code = CRAZYFLOW_SNIPPET.format(scripts=str(Path(__file__).resolve().parent), n=n, duration=duration_s)
    env = dict(os.environ, SCIPY_ARRAY_API="1")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    return float(result.stdout.strip().splitlines()[-1])


def fly_crazyflow(n: int, duration_s: float) -> float:
    """Wall seconds of the same flocking (flock) on crazyflow's simulator; its drones first fly to the starts (not timed)."""
    swarm = CrazyflowSwarm(n)
    mission = scenario(n)
    swarm.hold(grid_starts(n) + [0.0, 0.0, mission.takeoff_height_m], TAKEOFF_S)
    return flock(swarm, mission, duration_s)[0]


class CrazyflowSwarm:
    """crazyflow's simulator behind the states/send/advance calls flock makes.

    crazyflow (JAX and MuJoCo) steps its own physics at 500 Hz behind its Mellinger state
    controller, without LPS or an estimator; the full-state references are its state command.
    """

    PHYSICS_HZ = 500

    def __init__(self, n: int):
        from crazyflow.sim import Sim

        self.sim = Sim(n_drones=n, control="state", freq=self.PHYSICS_HZ)
        self.command = np.zeros((1, n, 16))  # position, velocity, acceleration, quaternion (x, y, z, w), body rates
        self.command[0, :, 12] = 1.0
        self.valid = np.ones(n, dtype=bool)
        self.t = 0.0

    def hold(self, positions: np.ndarray, duration_s: float) -> None:
        """Fly to positions (N, 3) and hold them for duration_s, in control ticks as flock will step.

        JAX compiles a step for each number of physics steps, so this also compiles flock's.
        """
        self.command[0, :, 0:3] = positions
        for _ in range(int(round(duration_s * RATE_HZ))):
            self.advance(1.0 / RATE_HZ)

    def states(self) -> SwarmState:
        data = self.sim.data.states
        return SwarmState(self.t, np.asarray(data.pos[0]), np.asarray(data.vel[0]), self.valid)

    def send(self, references) -> None:
        self.command[0, :, 0:3] = references.position
        self.command[0, :, 3:6] = references.velocity
        self.command[0, :, 6:9] = references.acceleration

    def advance(self, dt: float) -> None:
        self.sim.state_control(self.command)
        self.sim.step(int(round(dt * self.PHYSICS_HZ)))
        self.t += dt


def unicycle_sample_seconds(mission) -> tuple[float, float]:
    """Seconds per controller sample of the mission's unicycles hovering after takeoff: the transport's compiled
    step, and the design library's numpy tracking loop from the same states towards the same handle points."""
    transport = taken_off("unicycle", mission, mission.starts)
    try:
        tracking = transport.tracking
        twin = UnicycleTrackingLoop(load_controller(), tracking.constants, tracking.states, tracking.sample_time)
        targets, active = twin.handle_positions(), np.ones(mission.n_agents, dtype=bool)
        still = np.zeros_like(targets)
        start = time.perf_counter()
        for _ in range(UNICYCLE_SAMPLES):
            transport.advance(tracking.sample_time)
        compiled = (time.perf_counter() - start) / UNICYCLE_SAMPLES
        start = time.perf_counter()
        for _ in range(UNICYCLE_SAMPLES):
            twin.step(targets, active, still, still)
        return compiled, (time.perf_counter() - start) / UNICYCLE_SAMPLES
    finally:
        transport.close()


def fly_runner(agent_model: str, mission, duration_s: float) -> tuple[float, float]:
    """Wall seconds of the whole mission through the runner, flocking for duration_s on agent_model, and of its advance() calls."""
    from cfswarm.runner import MissionRunner
    from sim import open_sim_transport

    mission = mission.with_overrides(duration_s=duration_s)
    transport = open_sim_transport(dataclasses.replace(mission.sim, agent_model=agent_model), mission.starts,
                                   mission.anchors, realtime=False)
    simulator = {"seconds": 0.0}
    advance = transport.advance

    def timed_advance(dt: float) -> float:
        start = time.perf_counter()
        try:
            return advance(dt)
        finally:
            simulator["seconds"] += time.perf_counter() - start

    transport.advance = timed_advance
    start = time.perf_counter()
    MissionRunner(mission, transport, None, out=None).run()
    return time.perf_counter() - start, simulator["seconds"]


def report_unicycles(duration_s: float) -> None:
    """Mission IV's unicycles through the runner: the simulator's share of the flight, the ratios to baselines."""
    mission = load_mission(UNICYCLE_MISSION)
    fly_runner("unicycle", mission, UNICYCLE_WARM_UP_S)  # loads the kernels, untimed
    wall, simulator = fly_runner("unicycle", mission, duration_s)
    point_mass_wall, _ = fly_runner("point_mass", mission, duration_s)
    share = simulator / wall
    met = "met" if share < UNICYCLE_SIMULATOR_SHARE_TARGET else "NOT met"
    print(f"{mission.n_agents} LPV unicycles ({UNICYCLE_MISSION} through the runner, {mission.rate_hz:g} Hz), "
          f"{duration_s:g} s of flocking: {wall:.2f} s wall")
    print(f"    the simulator: {share:.1%} of the flight's wall time (target < {UNICYCLE_SIMULATOR_SHARE_TARGET:.0%}: {met})")
    print(f"    cost relative to the point-mass model: {wall / point_mass_wall:.2f}x")
    compiled, numpy_loop = unicycle_sample_seconds(mission)
    print(f"    one controller sample: compiled step {compiled * 1e6:.1f} us, the library's numpy tracking loop "
          f"{numpy_loop * 1e6:.1f} us ({numpy_loop / compiled:.1f}x)")


def auv_sample_seconds() -> tuple[float, float]:
    """Seconds per controller sample of AUV_AGENTS AUVs streamed to where they are after takeoff: the transport's
    compiled cascade (a tick's samples a call, as in flight), and the design library's numpy one from the same
    states towards the same references."""
    transport = taken_off("auv", scenario(AUV_AGENTS), grid_starts(AUV_AGENTS))
    try:
        tracking = transport.tracking
        twin = AuvTrackingLoop(*load_cascade(), tracking.design, tracking.states, tracking.sample_time)
        targets, active = twin.positions(), np.ones(AUV_AGENTS, dtype=bool)
        transport.send(References.hold(targets))
        samples = AUV_TICKS * int(round(1.0 / (RATE_HZ * tracking.sample_time)))
        start = time.perf_counter()
        for _ in range(AUV_TICKS):
            transport.advance(1.0 / RATE_HZ)
        compiled = (time.perf_counter() - start) / samples
        start = time.perf_counter()
        for _ in range(samples):
            twin.step(targets, active)
        return compiled, (time.perf_counter() - start) / samples
    finally:
        transport.close()


def report_auvs(duration_s: float) -> None:
    """AUV_AGENTS AUVs flocking: the real-time factor, the simulator's share, one sample compiled and in numpy."""
    wall, parts = fly("auv", AUV_AGENTS, duration_s)
    print(f"{AUV_AGENTS} LPV AUVs (source-seeking flocking, {RATE_HZ:g} Hz), {duration_s:g} s simulated: "
          f"{wall:.2f} s wall, real-time factor {duration_s / wall:.2f}x")
    print(f"    the simulator: {parts['advance() (the simulator)'] / wall:.1%} of wall time")
    compiled, numpy_loop = auv_sample_seconds()
    print(f"    one controller sample: compiled cascade {compiled * 1e6:.1f} us, the library's numpy cascade "
          f"{numpy_loop * 1e6:.1f} us ({numpy_loop / compiled:.1f}x)")


def _lap(parts: dict[str, float], label: str, since: float) -> float:
    """Add the time since `since` to parts[label]; returns now."""
    now = time.perf_counter()
    parts[label] += now - since
    return now


def startup_seconds(n: int) -> float:
    """Start-up of a fresh interpreter: imports, swarm construction, connect and the first step."""
    return _median_fresh_process(STARTUP_SNIPPET.format(n=n, spacing=SPACING_M))


def numba_floor_seconds() -> float:
    """What any numba program pays at start: import numpy and numba, and the first call of a cached kernel."""
    with tempfile.TemporaryDirectory() as probe:
        Path(probe, "numba_floor_probe.py").write_text(FLOOR_PROBE)
        return _median_fresh_process(FLOOR_SNIPPET.format(probe=probe))


def _median_fresh_process(code: str, runs: int = 3) -> float:
    """Median of the seconds `code` prints in `runs` fresh interpreters, after one unmeasured run.

    The children may write Python's bytecode cache, as a user's interpreter does (with
    PYTHONDONTWRITEBYTECODE set, every start would recompile the project's sources); the
    unmeasured run fills it and numba's cache first.
    """
    env = {name: value for name, value in os.environ.items() if name != "PYTHONDONTWRITEBYTECODE"}
    seconds = []
    for _ in range(runs + 1):
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
        seconds.append(float(result.stdout.strip().splitlines()[-1]))
    return float(np.median(seconds[1:]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, nargs="+", default=[3, 100, 1000])
    parser.add_argument("--duration", type=float, default=60.0, help="simulated seconds of flocking per swarm size")
    args = parser.parse_args()
    fly("crazyflie", SPLIT_MIN_DRONES, 0.1)  # loads the compiled loop, split in two threads, before anything is timed
    fly("unicycle", 3, 0.1)  # and the unicycles' step
    fly("auv", 3, 0.1)  # and the AUVs'
    floor = numba_floor_seconds()
    walls = {}
    for n in args.agents:
        startup = startup_seconds(n)
        wall, parts = fly("crazyflie", n, args.duration)
        walls[n] = wall
        point_mass_wall, _ = fly("point_mass", n, args.duration)
        factor = args.duration / wall
        target = TARGETS.get(n)
        verdict = "" if target is None else f" (target >= {target:g}x: {'met' if factor >= target else 'NOT met'})"
        reach = "everyone hears everyone" if n <= BROADCAST_LIMIT else f"comm range {LARGE_SWARM_COMM_RANGE_M:g} m"
        print(f"{n} drones ({reach}), {args.duration:g} s simulated: real-time factor {factor:.2f}x{verdict}")
        for label, seconds in sorted(parts.items(), key=lambda item: -item[1]):
            print(f"    {label:24s} {seconds / wall:6.1%} of wall time")
        transport_only = args.duration / max(wall - parts["flocking filter"] - parts["field sensor"], 1e-9)
        print(f"    transport path alone: {transport_only:.2f}x real time")
        print(f"    cost relative to the point-mass model: {wall / point_mass_wall:.1f}x")
        startup_target = STARTUP_TARGETS.get(n)
        startup_verdict = "" if startup_target is None else f" (target <= {startup_target:g} s: {'met' if startup <= startup_target else 'NOT met'})"
        print(f"    start-up (fresh process): {startup:.2f} s{startup_verdict}; numba's own start-up on this machine "
              f"is {floor:.2f} s of it, the project's {startup - floor:.2f} s")
    report_unicycles(args.duration)
    report_auvs(args.duration)
    crazyflow_wall = crazyflow_seconds(3, args.duration)
    if crazyflow_wall is None:
        print("crazyflow: not installed (pip install crazyflow; it brings JAX and MuJoCo), so no comparison run")
        return
    three_drone_wall = walls[3] if 3 in walls else fly("crazyflie", 3, args.duration)[0]
    print(f"crazyflow, 3 drones, {args.duration:g} s simulated (its 500 Hz physics without LPS or estimator, the same "
          f"flocking filter): real-time factor {args.duration / crazyflow_wall:.2f}x; cfswarm's full 3-drone pipeline "
          f"ran {crazyflow_wall / three_drone_wall:.1f}x as fast")


if __name__ == "__main__":
    main()
