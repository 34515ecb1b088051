# expect: params.stabilizer.estimator | not the Kalman filter
# the complementary estimator, which ignores the LPS
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 1, stored_value: 1}
