"""Solver throughput: particle-steps and pair interactions per second of fixed scenes, on 1
and 2 threads, on a quiet machine and beside a foreign busy process.

The logic is :mod:`sphflume.studies.pages.bench`; this file is its entry point.
"""

from sphflume.studies.pages.bench import main

if __name__ == "__main__":
    main()
