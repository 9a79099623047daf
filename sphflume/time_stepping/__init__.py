"""Time integration: the integrators, the variable timestep and the output schedules it lands on."""
