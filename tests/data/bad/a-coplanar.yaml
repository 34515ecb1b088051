# expect: anchors | coplanar
# all anchors at one height: no vertical fix
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchors:
  0: [0.0, 0.0, 0.15]
  2: [4.0, 0.0, 0.15]
  4: [4.0, 3.0, 0.15]
  6: [0.0, 3.0, 0.15]
  1: [2.0, 0.0, 0.15]
  3: [2.0, 3.0, 0.15]
