"""The shipped irregular-sea overtopping cases, end to end: q, Q*, Pov and EurOtop 2018.

The logic is :mod:`sphflume.studies.pages.irregular_overtopping`; this file is its entry point.
"""

from sphflume.studies.pages.irregular_overtopping import main

if __name__ == "__main__":
    main()
