"""Sinks: everything that consumes the simulation's output frames (recorder, FlightGear, rerun,
meshcat, terminal status). Each runs at its own rate by decimation from the one loop."""
