"""Saville overtopping over 20 waves: the absorbing, second-order piston and a draining basin.

The logic is :mod:`sphflume.studies.pages.saville_long_runs`; this file is its entry point.
"""

from sphflume.studies.pages.saville_long_runs import main

if __name__ == "__main__":
    main()
