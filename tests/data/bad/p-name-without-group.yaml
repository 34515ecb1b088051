# expect: params.xKp | param names are 'group.name'
# a param name without its group
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  xKp: {is_stored: true, default_value: 2.0, stored_value: 2.5}
