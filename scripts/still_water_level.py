"""Does still water keep its level? A tank at the Saville flume's depth, one run per density
treatment.

The logic is :mod:`sphflume.studies.pages.still_water_level`; this file is its entry point.
"""

from sphflume.studies.pages.still_water_level import main

if __name__ == "__main__":
    main()
