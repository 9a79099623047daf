"""Does the absorber's gauge read the piston's evanescent modes as a wave to absorb? Linear theory.

The logic is :mod:`sphflume.studies.pages.absorber_evanescent`; this file is its entry point.
"""

from sphflume.studies.pages.absorber_evanescent import main

if __name__ == "__main__":
    main()
