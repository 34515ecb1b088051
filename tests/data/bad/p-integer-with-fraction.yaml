# expect: params.stabilizer.estimator | is an integer param
# an estimator number with a fraction
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2.5}
