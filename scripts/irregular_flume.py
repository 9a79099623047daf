"""An irregular sea in a flat flume, measured: issue 16's generation and reflection tests.

The logic is :mod:`sphflume.studies.pages.irregular_flume`; this file is its entry point.
"""

from sphflume.studies.pages.irregular_flume import main

if __name__ == "__main__":
    main()
