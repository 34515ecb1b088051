# expect: params.deck.bcLoco | read-only
# deck.bcLoco is read-only in the firmware
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  deck.bcLoco: {is_stored: true, default_value: 1, stored_value: 1}
