"""Test tiers by suite directory: `fast` (unit and protocol suites) and `slow` (whole missions, fault matrix,
LPV synthesis, campaigns), so `-m fast` gives quick feedback and the default run covers both; and a parallel
run's kernels compiled once, before its workers start."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
WARM_UP_MISSION = TESTS / "data" / "missions" / "short-source-seeking.toml"
WARM_UP_LIMIT_S = 900.0  # a first compile on a loaded 2-core machine takes a few minutes
TIERS = {
    "core": "fast",
    "sim": "fast",
    "protocol": "fast",
    "viz": "fast",
    "scenario": "slow",
    "lpv": "slow",
    "campaign": "slow",
    "formation": "slow",
}


@pytest.hookimpl(tryfirst=True)  # before `-m` deselects by marker
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every test with its suite's tier; a suite without a tier is an error, not a test that no tier runs."""
    for item in items:
        suite = item.path.relative_to(TESTS).parts[0]
        if suite not in TIERS:
            raise pytest.UsageError(f"tests/{suite} has no tier: add it to TIERS in {Path(__file__).name}")
        item.add_marker(TIERS[suite])


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist starts its workers
def pytest_sessionstart(session: pytest.Session) -> None:
    """In the controller of a parallel run, fly one short SIL mission so numba compiles the kernels once.

    Otherwise both workers compile the same kernels at once, and a ground station that a UDP scenario
    test starts as a child process may compile inside its real-time flight while its drones wait.
    """
    config = session.config
    if not config.getoption("numprocesses", None) or config.getoption("collectonly") or hasattr(config, "workerinput"):
        return
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    with tempfile.TemporaryDirectory() as directory:
        flight = subprocess.run(
            [sys.executable, "-m", "cfswarm.cli", "fly", "--sim", "--fast", "--mission", str(WARM_UP_MISSION),
             "--record", str(Path(directory) / "warm-up.arrows")],
            capture_output=True, text=True, timeout=WARM_UP_LIMIT_S)
    if flight.returncode != 0 and reporter is not None:
        reporter.write_line(f"the kernels' warm-up flight exited {flight.returncode}; workers compile their own:\n"
                            f"{flight.stderr[-2000:]}", yellow=True)
