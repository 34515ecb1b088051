# expect: params.posCtlPid.xKd.value | unknown field
# an entry with 'value' instead of stored_value
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  posCtlPid.xKd: {is_stored: true, default_value: 0.0, value: 0.1}
