"""One Crazyradio's capacity shared by the emulated drones it serves: exchanges a second, spent per datagram.

A dongle serves its links one request/ack exchange at a time and the Crazyflie answers only in acks
(firmware_params/radio.yaml, checked by cfswarm.radio_budget). So each datagram a client sends costs one
exchange, whose ack can carry one packet back; a log packet with no ack to ride costs a poll
exchange of its own. When the exchanges of the moment are spent, a setpoint or a log packet is
lost, as on an over-budget real radio. Time is the simulation's, so a loaded test machine slows
the budget with the drones instead of changing what is lost.
"""

from __future__ import annotations

import numpy as np

BURST_S = 0.05  # exchanges saved up at most: the dongle cannot bank idle time beyond its USB queue


class RadioCapacity:
    """A budget of `exchanges_per_s` for n drones, refilled with simulated time."""

    def __init__(self, exchanges_per_s: float, n_drones: int):
        if not exchanges_per_s > 0:
            raise ValueError(f"a radio carries a positive number of exchanges a second, got {exchanges_per_s}")
        self.rate = float(exchanges_per_s)
        self.burst = max(1.0, self.rate * BURST_S)
        self.tokens = self.burst
        self.t = 0.0
        self.ack_waiting = np.zeros(n_drones, dtype=bool)  # (N,) an exchange's ack that can still carry a packet back

    def _refill(self, t: float) -> None:
        if t > self.t:
            self.tokens = min(self.burst, self.tokens + (t - self.t) * self.rate)
            self.t = t

    def uplink(self, drone: int, t: float) -> bool:
        """A datagram to the drone at simulated time t: whether an exchange carried it (it leaves an ack to ride)."""
        self._refill(t)
        if self.tokens < 1.0:
            return False
        self.tokens -= 1.0
        self.ack_waiting[drone] = True
        return True

    def downlink(self, drone: int, t: float) -> bool:
        """A packet from the drone at time t: whether it got back, on a waiting ack or a poll exchange of its own."""
        if self.ack_waiting[drone]:
            self.ack_waiting[drone] = False
            return True
        self._refill(t)
        if self.tokens < 1.0:
            return False
        self.tokens -= 1.0
        return True
