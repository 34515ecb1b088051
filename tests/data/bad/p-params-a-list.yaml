# expect: params | must map 'group.name'
# params as a list instead of a mapping
type: persistent_param_state
version: '1'
params:
  - stabilizer.estimator
