"""A run: the model (state + one step), the simulation loop that drives it, checkpoints and the
stability monitor.
"""
