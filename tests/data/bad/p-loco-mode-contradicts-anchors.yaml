# expect: params.loco.mode | contradicts the anchors
# loco.mode = 2 (TDoA2) with the arena's TDoA3 anchors
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  loco.mode: {is_stored: true, default_value: 2, stored_value: 2}
