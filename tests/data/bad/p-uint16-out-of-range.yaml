# expect: params.supervisor.landedTimeout | does not fit its type
# 70000 does not fit a uint16
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  supervisor.landedTimeout: {is_stored: true, default_value: 3000, stored_value: 70000}
