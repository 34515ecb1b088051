# expect: params.posCtlPid.xKp | is given twice
# posCtlPid.xKp twice: YAML would keep the last silently
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
  posCtlPid.xKp: {is_stored: true, default_value: 2.0, stored_value: 2.5}
  posCtlPid.xKp: {is_stored: true, default_value: 2.0, stored_value: 3.5}
