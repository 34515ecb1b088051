"""The Crazyflie firmware's control stack mirrored as arrays over drones: commander, high-level planner, supervisor,
controllers, mixer, estimator and the stabilizer loop that runs them at 1 kHz."""
