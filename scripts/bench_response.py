"""Echo round trips of 10 emulated drones through cflib, as cflib's sys_test rig times them (mean < 50 ms, max < 100 ms).

Run: python scripts/bench_response.py [--drones 10] [--rounds 20]. Prints the mean and max response
time per round over all drones and their ratio to the rig's limits.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile

import cflib.crtp
from cflib.crazyflie.swarm import CachedCfFactory, Swarm

from cfswarm.cflib_backend.echo import echo_all
from sim.loopback import served

MEAN_LIMIT_S = 0.05
MAX_LIMIT_S = 0.1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drones", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=20)
    args = parser.parse_args()
    cflib.crtp.init_drivers()
    with served(args.drones) as server, tempfile.TemporaryDirectory() as cache:
        with Swarm(server.uris, factory=CachedCfFactory(rw_cache=cache)) as swarm:
            crazyflies: list = []
            swarm.parallel_safe(lambda scf: crazyflies.append(scf.cf))
            means, maxima, lost = [], [], 0
            for round_ in range(args.rounds):
                sent, answered = echo_all(crazyflies, round_ % 256, timeout_s=1.0)
                times = [t - sent for t in answered.values()]
                lost += args.drones - len(times)
                if times:
                    means.append(statistics.fmean(times))
                    maxima.append(max(times))
    print(f"{args.drones} drones, {args.rounds} rounds, {lost} echoes unanswered")
    print(f"mean response {1e3 * statistics.fmean(means):.2f} ms (worst round {1e3 * max(means):.2f} ms, "
          f"{max(means) / MEAN_LIMIT_S:.2f} of the rig's 50 ms)")
    print(f"max response {1e3 * max(maxima):.2f} ms ({max(maxima) / MAX_LIMIT_S:.2f} of the rig's 100 ms)")


if __name__ == "__main__":
    main()
