# Settings of the Theorem 5.1 certificate (cfswarm certify): the SIL identification experiment
# and the graph-degree bound. Sources given per entry.
identification:
  chirp_speed_mps: 0.2        # ours: speed amplitude of the x chirp; small, inside every mission's speed limit
  chirp_low_hz: 0.02          # ours: slowest excited frequency (a 50 s period, below any flocking motion)
  chirp_high_hz: 2.0          # ours: fastest excited frequency (above the Crazyflie's ~1 Hz position loop)
  excitation_s: 40.0          # ours: chirp duration
  fade_in_s: 5.0              # ours: the chirp's amplitude rises from rest over this long, so the run starts without a
                              # velocity step (a unicycle first turns to the motion; that start-up is no input response)
  fit_samples_per_cycle: 5    # ours: the ARX model is fitted at 5 samples per cycle of chirp_high_hz
  max_model_order: 3          # ours: the best stable ARX model of order 1..3 is kept
  convergence_wait_s: 10.0    # ours: longest wait for the onboard estimators before the takeoff
laplacian:
  # Most neighbours an agent can have in a flock near its lattice spacing (Olfati-Saber 2006);
  # the thesis, Appendix A, uses 6 for planar graphs.
  max_degree_2d: 6
  max_degree_3d: 12
