"""Saville overtopping, resolution study: the four configurations (cases/saville/config1-4.toml)
at dx = 0.1, 0.075 and 0.05 m (finer if asked), run with ``sphflume batch``, and the page
cases/saville/VALIDATION.md written from the batch folder.

The logic is :mod:`sphflume.studies.pages.saville_convergence`; this file is its entry point.
"""

import sys

from sphflume.studies.pages.saville_convergence import main

if __name__ == "__main__":
    sys.exit(main())
