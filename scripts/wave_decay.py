"""Wave-height decay along a flat flume, per wavelength, at several resolutions H/dx.

The logic is :mod:`sphflume.studies.pages.wave_decay`; this file is its entry point.
"""

from sphflume.studies.pages.wave_decay import main

if __name__ == "__main__":
    main()
