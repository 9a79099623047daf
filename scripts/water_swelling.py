"""Does the water keep its volume? The particles' packing over a run, from its snapshots.

The logic is :mod:`sphflume.studies.pages.water_swelling`; this file is its entry point.
"""

from sphflume.studies.pages.water_swelling import main

if __name__ == "__main__":
    main()
