# expect: version | unsupported version
# a format version this ground station does not read
type: persistent_param_state
version: '2'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
