# expect: line 8 | not valid YAML
# an anchor line indented deeper than its neighbours
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchors:
  0: [0.0, 0.0, 0.15]
    1: [0.0, 0.0, 2.45]
  2: [4.0, 0.0, 0.15]
