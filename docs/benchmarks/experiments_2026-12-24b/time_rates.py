"""One force evaluation (`evaluate_rates`) on the state of state.py, timed 40 times on one
thread (min, first quartile, median, ms), and its rates saved to SAVE (an .npz) to compare
two checkouts' results."""

import os
import time

import numba
import numpy as np
from state import ROOT, load

numba.set_num_threads(int(os.environ.get("THREADS", "1")))
from sphflume.sph import rates as R  # noqa: E402  (after state put ROOT on the path)

model, physics, particles, start, index, rates = load()
# the pair-symmetric experiment's checkout takes the list's halves from the model's list
halves = {"halves": model.neighbours.halves} if hasattr(model.neighbours, "halves") else {}
rates = R.evaluate_rates(physics, particles, start, index, rates, fresh=True, **halves)
rates = R.evaluate_rates(physics, particles, start, index, rates, fresh=False, **halves)
fields = ("ax", "az", "drho", "mu_max", "txx", "txz", "tzz")
np.savez(os.environ.get("SAVE", "/tmp/rates.npz"), **{f: getattr(rates, f) for f in fields})
times = []
for _ in range(40):
    started = time.perf_counter()
    rates = R.evaluate_rates(physics, particles, start, index, rates, fresh=False, **halves)
    times.append((time.perf_counter() - started) * 1e3)
times = np.sort(times)
print(f"{ROOT}: min {times[0]:.2f} p25 {times[10]:.2f} median {np.median(times):.2f} ms")
