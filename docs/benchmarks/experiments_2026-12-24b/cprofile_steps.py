"""400 steps of the developed Saville flow (from the t = 40 s checkpoint, two threads) under
cProfile, after 20 unprofiled ones: the 25 functions with the most time of their own."""

import cProfile
import os
import pstats

import numba
from state import resumed

numba.set_num_threads(int(os.environ.get("THREADS", "2")))
setup, simulation = resumed()
for _ in range(20):
    simulation.step(60.0)
profile = cProfile.Profile()
profile.enable()
for _ in range(400):
    simulation.step(60.0)
profile.disable()
pstats.Stats(profile).sort_stats("tottime").print_stats(25)
