"""The Crazyflie's peer-to-peer radio as the neighbours' measurements reach an on-board agent: rate, latency, loss.

By default an agent's gradient fit uses its neighbours' measurements as the ground station holds
them at the tick. With `[sim.peer_radio]` each agent instead broadcasts its (position, signed psi)
`rate_hz` times a second; each receiver gets each broadcast `latency_s` later, or loses it with
probability `loss`, independently per receiver and packet; and agent i fits its gradient on the
LAST packet it holds from each neighbour, however old. That is what an on-board, distributed
deployment like the thesis's would see.

The public figures behind the defaults (cfswarm.sim_config's DEFAULT_*; Bitcraze's Peer to Peer API page of the crazyflie-firmware
documentation, docs/functional-areas/p2p_api.md, and the threads it links):
- P2P packets are broadcast only and unacknowledged (`radiolinkSendP2PPacketBroadcast`, no
  unicast, no retry), carry at most P2P_MAX_DATA_SIZE = 60 bytes of payload (x, y, z, psi as four
  floats are 16), and go out on the same 2.4 GHz channel as the CRTP link;
- a Crazyradio PA polls its Crazyflie "pretty much non-stop by design", leaving no air time for
  P2P, so the docs advise `rate_limit=100` (100 Hz polling) on the radio URI
  (crazyflie-lib-python #257 and #259; crazyflie-firmware #817: "p2p makes the cfclient
  connection through crazyradio unstable");
- Bitcraze's token-ring layer on top of P2P (docs/functional-areas/p2p_DTR_api.md) exists so that
  "only one Crazyflie broadcasts data [at a time], which leads to less packet collisions and
  losses": plain P2P broadcasts collide and are lost, by how much the docs do not say;
- the STM32 -> nRF51 -> air path: an echo round trip over CRTP is expected under 10 ms and was
  measured at up to 80-90 ms in Bitcraze's system tests (crazyflie-firmware #435).
No published measurement of P2P latency or loss between flying Crazyflies was found (searched:
Bitcraze docs, blog, forum, GitHub issues and the papers that use P2P). The defaults below are
therefore assumptions, each said where it is set.
"""

from __future__ import annotations

import numpy as np

from cfswarm.estimation import FitPoints
from cfswarm.sim_config import PeerRadioConfig

SEED_STREAM = 0x9E2B  # the channel's own numpy stream, independent of the simulator's and the field sensor's
DUE_TOLERANCE_S = 1e-9  # a broadcast or delivery time equal to a tick's time, up to rounding, falls on that tick


class PeerRadio:
    """The P2P channel between N agents in m dimensions and what each agent last received from each other.

    held_position (N, N, m), held_psi (N, N) and held_sent (N, N) are receiver by sender: the last
    packet receiver i got from sender j (NaN where it never heard from j). Packets in flight wait in
    a queue of broadcasts, one entry per tick with a broadcast, so the per-tick work is arrays over
    agents; the queue holds about latency_s * rate_hz entries.
    """

    def __init__(self, config: PeerRadioConfig, n_agents: int, dimension: int, t0: float):
        self.config = config
        self.period = 1.0 / config.rate_hz
        self.rng = np.random.default_rng(np.random.SeedSequence([config.seed, SEED_STREAM]))
        # the drones' broadcast timers are not synchronised: each starts at its own phase within a period
        self.next_broadcast = t0 + self.rng.uniform(0.0, self.period, n_agents)
        self.held_position = np.full((n_agents, n_agents, dimension), np.nan)
        self.held_psi = np.full((n_agents, n_agents), np.nan)
        self.held_sent = np.full((n_agents, n_agents), np.nan)
        # (arrival time, broadcast time, senders (S,), their positions (S, m) and signed psi (S,), received (N, S))
        self._in_flight: list[tuple[float, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.sent = 0  # packets offered to receivers (sender-receiver pairs), for statistics
        self.delivered = 0

    def tick(self, t: float, x: np.ndarray, signed_psi: np.ndarray, index: np.ndarray) -> None:
        """Broadcast from the agents in index (rows of x (K, m), signed_psi (K,)) whose timer is due; deliver what has arrived by t.

        An agent without a valid state this tick (not in index) has no fix to send and skips its
        broadcast. Each due broadcast reaches each other agent latency_s later, or is lost.
        """
        n = self.held_psi.shape[0]
        due_all = t >= self.next_broadcast - DUE_TOLERANCE_S  # (N,)
        if due_all.any():
            self.next_broadcast[due_all] += self.period
            behind = self.next_broadcast <= t + DUE_TOLERANCE_S  # a rate above the tick rate: once per tick
            self.next_broadcast[behind] = t + self.period
            rows = np.flatnonzero(due_all[index])  # rows of x that broadcast now
            if rows.size:
                senders = index[rows]
                received = self.rng.random((n, rows.size)) >= self.config.loss  # (receivers, senders)
                received[senders, np.arange(rows.size)] = False  # no agent receives its own broadcast
                self.sent += (n - 1) * rows.size
                self._in_flight.append((t + self.config.latency_s, t, senders, x[rows].copy(),
                                        signed_psi[rows].copy(), received))
        while self._in_flight and self._in_flight[0][0] <= t + DUE_TOLERANCE_S:
            _, sent, senders, positions, values, received = self._in_flight.pop(0)
            receiver, column = np.nonzero(received)
            sender = senders[column]
            self.held_position[receiver, sender] = positions[column]
            self.held_psi[receiver, sender] = values[column]
            self.held_sent[receiver, sender] = sent
            self.delivered += receiver.size

    def ages(self, t: float) -> np.ndarray:
        """(N, N) how old, at t, receiver i's last packet from sender j is (NaN where none came): latency plus
        the time since that broadcast was delivered."""
        return t - self.held_sent

    def extend(self, x: np.ndarray, signed_psi: np.ndarray, index: np.ndarray, comm_range: float) -> FitPoints:
        """The fit's points: the K agents of this tick (x (K, m), signed_psi), then every packet an agent holds
        from a neighbour, paired with that agent only (pairs (P, 2) of rows).

        A neighbour is a sender whose last packet places it within comm_range of the receiver's own
        position now, which the receiver can tell on board; senders never heard from are left out.
        """
        k = x.shape[0]
        held = self.held_position[index]  # (K, N, m): what each agent of this tick holds
        gap = held - x[:, None, :]
        with np.errstate(invalid="ignore"):
            usable = np.einsum("ijk,ijk->ij", gap, gap) <= comm_range * comm_range  # NaN (never heard) is False
        row, sender = np.nonzero(usable)
        points = np.concatenate([x, held[row, sender]])
        values = np.concatenate([signed_psi, self.held_psi[index[row], sender]])
        pairs = np.column_stack([row, k + np.arange(row.size)]).astype(np.intp)
        return FitPoints(np.ascontiguousarray(points), np.ascontiguousarray(values), pairs)
