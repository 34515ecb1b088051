# expect: line 9 | flow mapping that starts on line 8
# a flow mapping without its closing brace
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  posCtlPid.xKp: {is_stored: true, default_value: 2.0, stored_value: 2.5
  loco.mode: {is_stored: true, default_value: 3, stored_value: 3}
