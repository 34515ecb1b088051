# expect: params.flocking.gain | the firmware has no such param
# a param group the firmware does not have
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  flocking.gain: {is_stored: true, default_value: 1.0, stored_value: 1.0}
