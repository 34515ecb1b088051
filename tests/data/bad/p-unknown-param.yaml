# expect: params.posCtlPid.xKq | the firmware has no such param
# a param the firmware does not have (typo of xKp)
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  posCtlPid.xKq: {is_stored: true, default_value: 2.0, stored_value: 2.5}
