# LPS anchor layout of the thesis arena (section 5.5.1): a 4 m x 3 m area with two
# Loco Positioning anchors at each corner, one low and one high. The ids are the
# anchors' own ids (0..7, the eight TDoA2/TDoA3 slots); positions in metres, world
# frame, z up, origin at the floor corner where anchor 0 stands.
# The thesis gives the corners but not the heights: 0.15 m and 2.45 m are a common
# low/high split for a 2.5 m lab ceiling (the low anchors on the floor stand, the
# high ones just below the ceiling), which keeps the vertical geometry well conditioned.
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchors:
  0: [0.0, 0.0, 0.15]
  1: [0.0, 0.0, 2.45]
  2: [4.0, 0.0, 0.15]
  3: [4.0, 0.0, 2.45]
  4: [4.0, 3.0, 0.15]
  5: [4.0, 3.0, 2.45]
  6: [0.0, 3.0, 0.15]
  7: [0.0, 3.0, 2.45]
