# The dynamic unicycle of thesis section 3.1 and the S/KS weights of its LPV tracking loop.
# Every number says where it comes from; "assumed" marks values the thesis does not state
# (its unicycle mass, inertia, handle distance, rate bound and sampling time are not given).
unicycle:
  mass_kg: 1.0                 # assumed: m in (3.1); a 1 kg ground robot
  yaw_inertia_kg_m2: 0.05      # assumed: I_z in (3.1); 1 kg disc of about 0.3 m radius
  controller_sample_time_s: 0.01  # the SIL runs the LPV controller discretised (zero-order hold) at 100 Hz
  handle_distance_m: 0.5       # assumed: d in (3.2), d != 0; gamma falls with d (d = 0.1 m gives 1.17, 0.5 m gives 0.86)
scheduling:
  rho: v_t                     # thesis (3.10): the one scheduling parameter is v_t (m/s)
  rho_min: -1.0                # thesis 3.1.2: "parameter range rho = [-1 1]"
  rho_max: 1.0
  rate_bound: 2.0              # assumed: |d v_t / dt| <= 2 m/s^2; the SIL holds its schedule to it (1 s filter, cfswarm.lpv.scheduling)
  grid_points: 5               # default synthesis grid over [rho_min, rho_max]
  x_basis_degree: 0            # X constant: the controller needs no measurement of d v_t/dt
  y_basis_degree: 2            # Y(rho) = Y0 + rho Y1 + rho^2 Y2, the parameter-dependent Lyapunov block
  gamma_backoff: 1.05          # controller built at 1.05 x the optimal gamma, for a well-conditioned controller
continuous_time:
  thesis_gamma: 0.8455         # thesis 3.1.2
  # W(s) = (a s + b) / (s + c), one filter per output channel, thesis (3.12)
  w_s: {a: 0.8, b: 0.1, c: 0.0001}
  w_ks: {a: 0.7, b: 10.0, c: 10000.0}
discrete_time:
  thesis_gamma: 1.3079         # thesis 4.4, gamma_g
  # Section 4.4 is another application (15 agents in formation among obstacles) and states
  # neither T_s nor m, I_z, d for its unicycles (3.11). gamma_g moves most with d (the rotation
  # T_s v_t / d of (3.11)): with the mass and inertia above, d = 0.5 m gives 0.255, 0.3 m 0.39,
  # 0.2 m 0.64, 0.15 m 0.98, 0.125 m 1.304, 0.1 m 1.99; T_s in 0.005..0.3 s, m up to 20 kg or
  # other inertias do not reach 1.3079 at d = 0.5 m, and the formulation is not the cause
  # (README, LPV agents). So d here is calibrated, not confirmed: the value that reproduces the
  # thesis's gamma_g. It is not the CT example's d: at 0.125 m the design of 3.1.2 gives 1.04.
  handle_distance_m: 0.125     # calibrated on gamma_g = 1.3079 (see above); section 4.4 does not state it
  sample_time_s: 0.01          # assumed: T_s in (3.11), not in the thesis; the SIL's 100 Hz controller step
  # W(z) = (b0 + b1 z^-1) / (1 + a1 z^-1), one filter per output channel, thesis (4.23)
  w_t: {b0: 0.001, b1: 0.001, a1: -0.999}
  w_ut: {b0: 0.13, b1: -0.13, a1: -0.71}
