"""Rerun views of a swarm flight, live and from a record: the scene, time series, event log and layout."""
