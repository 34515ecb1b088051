# expect: type | must be 'persistent_param_state'
# an anchor file given as the param file
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchors:
  0: [0.0, 0.0, 0.15]
