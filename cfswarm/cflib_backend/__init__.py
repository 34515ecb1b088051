"""The real backend: Crazyflies through Bitcraze's cflib (links, telemetry, setpoint streaming, TOC cache, pre-flight configuration)."""
