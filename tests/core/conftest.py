"""Fixtures of the core suite: the built-in missions as raw TOML dicts."""

import pytest

from flights import builtin_raw


@pytest.fixture
def source_seeking_raw():
    return builtin_raw("source-seeking")


@pytest.fixture
def level_monitoring_raw():
    return builtin_raw("level-monitoring")
