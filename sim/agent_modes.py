"""The modes of a point-mass or unicycle agent, as the Crazyflie shows them to the ground station.

Plain integers in a module of their own, so the unicycle's kernel reads them without importing
the transports (and what they import) into what the numba cache key must cover.
"""

GROUND, HIGH_LEVEL, SETPOINT, LANDING, FALLING = range(5)
