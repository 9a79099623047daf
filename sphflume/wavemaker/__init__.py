"""Wave generation: linear and second-order wavemaker theory, paddle motion laws, active absorption,
irregular seas and the paddle set-up of a case.
"""
