# expect: params.commander.enHighLevel | does not fit its type
# -1 in a uint8 param
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  commander.enHighLevel: {is_stored: true, default_value: 1, stored_value: -1}
