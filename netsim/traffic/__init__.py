"""Traffic: train longitudinal dynamics, driving and braking, and (later) the SUMO adapter."""
