# expect: anchors.9 | tdoa2 anchor ids are the TDMA slots
# anchor 9 in TDoA2, which has slots 0..7
type: lps_anchor_layout
version: '1'
mode: tdoa2
anchors:
  0: [0.0, 0.0, 0.15]
  1: [0.0, 0.0, 2.45]
  2: [4.0, 0.0, 0.15]
  3: [4.0, 0.0, 2.45]
  4: [4.0, 3.0, 0.15]
  5: [4.0, 3.0, 2.45]
  7: [0.0, 3.0, 2.45]
  9: [0.0, 3.0, 0.15]
