"""Where the irregular flume's sea loses its height: generation or the way, and resolution.

The logic is :mod:`sphflume.studies.pages.irregular_resolution`; this file is its entry point.
"""

from sphflume.studies.pages.irregular_resolution import main

if __name__ == "__main__":
    main()
