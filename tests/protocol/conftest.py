"""Fixtures of the protocol suite: one served emulated drone, a fresh TOC cache directory."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from sim.loopback import served
from sim.serve import Server


@pytest.fixture
def one_drone() -> Iterator[Server]:
    with served(1) as server:
        yield server


@pytest.fixture
def cache_dir(tmp_path):
    path = tmp_path / "toc"
    path.mkdir()
    return path
