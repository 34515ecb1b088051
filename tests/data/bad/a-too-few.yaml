# expect: anchors | needs at least 5 anchors
# four anchors cannot give a TDoA3 3-D fix
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchors:
  0: [0.0, 0.0, 0.15]
  3: [4.0, 0.0, 2.45]
  4: [4.0, 3.0, 0.15]
  7: [0.0, 3.0, 2.45]
