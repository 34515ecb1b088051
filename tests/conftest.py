"""Test tiers by suite directory: `fast` (unit and protocol suites) and `slow` (whole missions, fault matrix,
LPV synthesis, campaigns), so `-m fast` gives quick feedback and the default run covers both."""

from __future__ import annotations

from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
TIERS = {
    "core": "fast",
    "sim": "fast",
    "protocol": "fast",
    "viz": "fast",
    "scenario": "slow",
    "lpv": "slow",
    "campaign": "slow",
}


@pytest.hookimpl(tryfirst=True)  # before `-m` deselects by marker
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every test with its suite's tier; a suite without a tier is an error, not a test that no tier runs."""
    for item in items:
        suite = item.path.relative_to(TESTS).parts[0]
        if suite not in TIERS:
            raise pytest.UsageError(f"tests/{suite} has no tier: add it to TIERS in {Path(__file__).name}")
        item.add_marker(TIERS[suite])
