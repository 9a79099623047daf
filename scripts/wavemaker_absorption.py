"""Active absorption at the piston, measured: the two tests of issue 15 in a flat flume.

The logic is :mod:`sphflume.studies.pages.wavemaker_absorption`; this file is its entry point.
"""

from sphflume.studies.pages.wavemaker_absorption import main

if __name__ == "__main__":
    main()
