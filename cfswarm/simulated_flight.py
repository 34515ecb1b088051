"""One simulated flight, assembled in one place: the mission's swarm, its runner and its record, closed in order.

The campaign, the reference-flight recorder and the fault matrix fly this way; the CLI's `fly`
adds a visualisation, landing on signals and the cflib backend around the same parts.
"""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

from cfswarm.backend import open_simulated, record_metadata
from cfswarm.mission import Mission
from cfswarm.record import Recorder
from cfswarm.runner import FlightResult, MissionRunner
from cfswarm.transport import Transport


def fly_simulated(mission: Mission, record: str | Path | None = None, out: TextIO | None = None,
                  transport: Transport | None = None) -> FlightResult:
    """Fly `mission` in simulated time; record it to `record` (replacing a file there) when given.

    The swarm is opened and closed here unless `transport` is given: a given one stays open, so
    the caller can watch the swarm after the flight (the fault matrix lets the watchdogs act).
    """
    recorder = None
    if record is not None:
        recorder = Recorder(record, mission.raw, mission.sim.seed, record_metadata(mission, simulated=True),
                            overwrite=True)
    try:
        swarm = transport if transport is not None else open_simulated(mission, realtime=False)
        try:
            return MissionRunner(mission, swarm, recorder, None, out).run()
        finally:
            if transport is None:
                swarm.close()
    finally:
        if recorder is not None:
            recorder.close()
