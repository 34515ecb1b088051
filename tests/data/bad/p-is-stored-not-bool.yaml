# expect: params.posCtlPid.xKi.is_stored | must be true or false
# is_stored given as yes-or-no text
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  posCtlPid.xKi: {is_stored: stored, default_value: 0.0, stored_value: 0.1}
