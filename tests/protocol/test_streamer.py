"""The setpoint streamer: batches reach the drones from its own thread, and nothing goes out after a cancel."""

from __future__ import annotations

import numpy as np

from cflib_harness import linked, wait_until
from cfswarm.cflib_backend.setpoints import encode_full_state
from cfswarm.cflib_backend.streamer import SetpointStreamer
from cfswarm.swarm_state import References

PORT_COMMANDER_GENERIC = 7


def setpoints_received(server) -> int:
    return int(server.firmware.router.handled[0, PORT_COMMANDER_GENERIC])


def test_submitted_setpoints_reach_the_drone(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        streamer = SetpointStreamer()
        try:
            payload = encode_full_state(References.hold(np.array([[0.5, 0.5, 0.0]])))[0]
            streamer.submit([(link, payload)])
            assert wait_until(lambda: setpoints_received(one_drone) == 1, 5.0)
        finally:
            streamer.close()


def test_no_setpoint_goes_out_once_cancel_returns(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        streamer = SetpointStreamer()
        try:
            payload = encode_full_state(References.hold(np.array([[0.5, 0.5, 0.0]])))[0]
            for _ in range(200):
                streamer.submit([(link, payload)])
            assert streamer.cancel()
            sent = streamer.batches_sent
            assert wait_until(lambda: setpoints_received(one_drone) == sent, 5.0), "a sent setpoint never arrived"
        finally:
            streamer.close()  # its thread has ended: whatever it was going to send is counted below
        assert streamer.batches_sent == sent and setpoints_received(one_drone) == sent
        assert sent + streamer.batches_superseded <= 200
