# expect: type | must be 'lps_anchor_layout'
# a param file given as the anchor file
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
