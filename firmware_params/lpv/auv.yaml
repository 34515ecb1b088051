# The Hippocampus AUV of thesis section 3.2 (model (3.13), Table 3.1) and the S/KS weights of its
# cascaded LPV tracking loop (Figure 3.12, (3.16)-(3.17)). Every number says where it comes from;
# "assumed" marks values the thesis does not state. Hydrodynamic derivatives keep the thesis's
# (Fossen's) sign: negative, so that M_A = -diag(X_vdot, ...) and D(nu) = -diag(X_|u| |u|, ...) are positive.
vehicle:
  mass_kg: 1.43                                 # Table 3.1: m
  inertia_kg_m2: [0.00241, 0.01072, 0.01072]    # Table 3.1: I_x, I_y, I_z
  added_mass_kg: [-1.11, -2.80, -2.80]          # Table 3.1: X_vdot, Y_vdot = Z_vdot
  added_inertia_kg_m2: [-0.0018, -0.0095, -0.0095]  # Table 3.1: K_wdot, M_wdot = N_wdot
  damping_kg_per_m: [-4.56, -17.36, -17.36]     # Table 3.1: X_|v|, Y_|v| = Z_|v| (quadratic surge, sway, heave)
  angular_damping_kg_m2: [-0.0028, -0.0476, -0.0476]  # Table 3.1: K_|w|, M_|w| = N_|w| (quadratic roll, pitch, yaw)
  # assumed: z_g, the buoyancy point's height above the centre of gravity (section 3.2), is not in
  # Table 3.1. 1 cm: a small ballast offset for a hull of about 5.8 cm radius (I_x = m r^2 / 2), a
  # roll restoring frequency sqrt(z_g m g / (I_x - K_wdot)) of 5.8 rad/s; the vehicle is neutrally buoyant.
  buoyancy_offset_m: 0.01
  gravity_m_s2: 9.81
  max_surge_speed_m_s: 1.5                      # section 3.2: "v_xB max = 1.5 m/sec"
  # assumed: the thesis gives no sampling time; 1 ms keeps the ZOH lag of the 163 rad/s inner loop under 5 degrees
  controller_sample_time_s: 0.001
# W(s) = gain (s + zero) / (s + pole), one filter per channel.
# Scheduling grids: the thesis names rho_in and rho_out (section 3.2.1) but not their ranges or grids.
# The controllers use constant Lyapunov matrices, so no parameter rate bound is needed (or measured).
inner:                                           # G_in (3.15): attitude [phi, theta, psi] by torques
  thesis_gamma: 4.133                            # section 3.2.2, gamma_in
  thesis_bandwidth_rad_s: 163                    # section 3.2.2, omega_in
  w_s: {gain: 0.8, zero: 75.0, pole: 0.3}        # (3.16)
  w_ks: {gain: 1000.0, zero: 1517.0, pole: 1.011e+7}  # (3.16)
  # Not the thesis's: W_ks's pole of 1e7 rad/s against W_s's 0.3 rad/s is a spread CLARABEL cannot
  # solve, so the synthesis moves weight poles above this cap down to it, keeping gain/pole and so
  # the weight below the cap; 1e4 rad/s is above the 1 kHz controller's Nyquist frequency (3142 rad/s)
  solver_pole_cap_rad_s: 1.0e+4
  scheduling:                                    # rho_in = [theta, |omega_x|, |omega_y|, |omega_z|]
    pitch_rad: {low: -0.6, high: 0.6, points: 3}         # assumed: +-34 degrees
    roll_rate_rad_s: {low: 0.0, high: 3.0, points: 2}    # assumed
    pitch_rate_rad_s: {low: 0.0, high: 3.0, points: 2}   # assumed
    yaw_rate_rad_s: {low: 0.0, high: 3.0, points: 2}     # assumed
outer:                                           # G_out (3.14): position by [f, theta, psi]
  thesis_gamma: 2.6031                           # section 3.2.2, gamma = gamma_out
  thesis_bandwidth_rad_s: 1.02                   # section 3.2.2, omega_out
  w_s: {gain: 0.8, zero: 0.75, pole: 0.0015}     # (3.17)
  w_ks: {gain: 1000.0, zero: 60.3, pole: 6.03e+6}   # (3.17)
  # as above; 1e3 rad/s, a thousand times the outer bandwidth (1e4 stops CLARABEL on a numerical error)
  solver_pole_cap_rad_s: 1.0e+3
  scheduling:                                    # rho_out = [theta, psi, v_xB, v_yB, v_zB], angles relative to the path frame
    pitch_rad: {low: -0.3, high: 0.3, points: 2}         # assumed
    yaw_rad: {low: -0.3, high: 0.3, points: 2}           # assumed
    # assumed: from 0.25 m/s; at v_xB = 0 the angles no longer move the vehicle ((3.14)'s B has u/2) and
    # the lateral position is not stabilisable, so the grid stops short of it
    surge_m_s: {low: 0.25, high: 1.5, points: 3}
    # assumed: +-0.2 m/s; (3.14) drives v_yB, v_zB by nothing but their damping, so at 0 m/s they are
    # uncontrollable integrators no controller stabilises: the grid takes the two signed ends only
    sway_m_s: {low: -0.2, high: 0.2, points: 2}
    heave_m_s: {low: -0.2, high: 0.2, points: 2}         # assumed
