"""cfswarm: ground station and SIL bridge for Crazyflie 2.1 swarms doing scalar-field flocking."""

__version__ = "0.1.0"
