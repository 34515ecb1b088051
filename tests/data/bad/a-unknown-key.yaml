# expect: anchor | unknown key
# 'anchor' instead of 'anchors'
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchor:
  0: [0.0, 0.0, 0.15]
