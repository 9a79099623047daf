"""Long-term drift of water at rest: the hydrostatic tank held for 30 s (or --duration).

The logic is :mod:`sphflume.studies.pages.hydrostatic_drift`; this file is its entry point.
"""

from sphflume.studies.pages.hydrostatic_drift import main

if __name__ == "__main__":
    main()
