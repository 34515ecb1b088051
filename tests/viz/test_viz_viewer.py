"""Finding the local viewer for --viz live (without starting a viewer window)."""

from __future__ import annotations

import socket

import pytest

from cfswarm.viz.viewer import ensure_viewer, viewer_listening


@pytest.fixture
def listener():
    """A TCP listener on 127.0.0.1 standing where a running viewer would be; closed after the test."""
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    yield server.getsockname()[1]
    server.close()


def test_a_viewer_already_listening_is_used_as_it_is(listener):
    assert ensure_viewer(listener) == f"rerun+http://127.0.0.1:{listener}/proxy"


def test_a_closed_port_has_no_viewer(listener):
    free = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    free.bind(("127.0.0.1", 0))
    port = free.getsockname()[1]
    free.close()
    assert viewer_listening(listener) and not viewer_listening(port)
