"""Why sphflume and DualSPHysics disagree on Saville configuration 1: the runs of the diagnosis.

The logic is :mod:`sphflume.studies.pages.saville_diagnosis`; this file is its entry point.
"""

from sphflume.studies.pages.saville_diagnosis import main

if __name__ == "__main__":
    main()
