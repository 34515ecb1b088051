"""LPV agent models, LMI controller synthesis and analysis, and the flocking stability certificate.

The physical layer of the thesis: nonholonomic agents as quasi-LPV systems (chapter 3), tracked by
gain-scheduled controllers synthesised with LMIs (chapter 2, Algorithm 1), whose induced L2 gain
enters the flocking condition of Theorem 5.1. Every LMI is solved with cvxpy.
"""
