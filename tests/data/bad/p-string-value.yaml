# expect: params.posCtlPid.yKp.stored_value | must be a number
# a gain given as a word
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  posCtlPid.yKp: {is_stored: true, default_value: 2.0, stored_value: two}
