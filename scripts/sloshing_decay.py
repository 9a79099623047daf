"""Numerical damping of a standing wave in a closed tank: a cheap stand-in for the flat flume.

The logic is :mod:`sphflume.studies.pages.sloshing_decay`; this file is its entry point.
"""

from sphflume.studies.pages.sloshing_decay import main

if __name__ == "__main__":
    main()
