# Params the ground station writes to every drone before flight (and reads back to
# verify), in cflib's persistent-param format, so a file exported by cfclient works too.
type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}    # extended Kalman filter (LPS)
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}   # PID cascade
  commander.enHighLevel: {is_stored: true, default_value: 1, stored_value: 1}   # no-op since 2024, harmless
  loco.mode: {is_stored: true, default_value: 3, stored_value: 3}               # TDoA3, as the anchor file says
