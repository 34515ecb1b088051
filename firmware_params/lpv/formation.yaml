# Chapter 4 of the thesis, section 4.4: the interaction graph, the robust information flow filter
# of the separated design and the weights of the coupled design. Every number says where it comes
# from; "ours" marks values the thesis does not state. The agents are section 4.4's DT unicycles
# (3.11) of unicycle.yaml's discrete_time table (its calibrated d and assumed T_s).
graph:
  # Figure 4.6 as printed in (4.20): row i lists the agents agent i listens to (numbered from 1), each with
  # weight 1/|N_i|, so L = I - D^-1 A is the normalized Laplacian. Agent 5 listens to nobody: it is
  # the (virtual) leader, its row of L is zero.
  neighbours:
    - [2, 3]                # agent 1
    - [1, 3, 4, 5]          # agent 2
    - [1, 2, 5, 6]          # agent 3
    - [2, 5, 7, 8]          # agent 4
    - []                    # agent 5
    - [3, 5, 9, 10]         # agent 6
    - [4, 8, 11, 12]        # agent 7
    - [4, 5, 7, 9, 12, 13]  # agent 8
    - [5, 6, 8, 10, 13, 14] # agent 9
    - [6, 9, 14, 15]        # agent 10
    - [7, 12]               # agent 11
    - [7, 8, 11, 13]        # agent 12
    - [8, 9, 12, 14]        # agent 13
    - [9, 10, 13, 15]       # agent 14
    - [10, 14]              # agent 15
  thesis_lambda_2: 0.0821      # thesis 4.4, the Fiedler eigenvalue of (4.20)
  thesis_lambda_max: 1.5       # thesis 4.4
integrator_pole: 0.9999        # ours: a weight printed with a pole at z = 1 (W_f of (4.21) and (4.24)) is
                               # synthesised with its pole here; an undetectable mode on the unit circle
                               # admits no strict LMI solution
information_flow_filter:
  thesis_gamma: 1.4509         # thesis 4.4, gamma_F
  # W_f(z) = (b0 + b1 z^-1) / (1 + a1 z^-1) I_2 on the formation error, thesis (4.21)
  w_f: {b0: 0.8, b1: -0.7, a1: -1.0}
  # F(z) of thesis (4.22), the filter the thesis reports, kept to compare the synthesised one with
  thesis_filter: {b0: 0.1182, b1: 1.821e-5, a1: -1.0}
coupled:
  thesis_gamma: 2.82           # thesis 4.4, gamma_c of the closed-loop modal subsystem; with unicycle.yaml's
                               # d = 0.125 m (calibrated on gamma_g) Algorithm 1 gives 3.09, with 0.13 m 2.80
  # thesis (4.24): formation error, tracking error and local control effort
  w_f: {b0: 0.002, b1: 0.0, a1: -1.0}
  w_t: {b0: 0.0021, b1: 0.0021, a1: -0.9998}
  w_ut: {b0: 0.39, b1: -0.39, a1: -0.6}
  # The pre-filter J on the virtual reference p. The thesis prints 0.6321 / (1 - 0.3679 z^-1), which
  # has a feedthrough and a DC gain of 1.72, but (4.2) gives J no D and the text asks for no direct
  # feedthrough from control input to measurement; 0.6321 z^-1 / (1 - 0.3679 z^-1) has both and a
  # DC gain of 1 (the zero-order hold of a first-order lag with a T_s = 1), so that is the one used.
  j: {b0: 0.0, b1: 0.6321, a1: -0.3679}
