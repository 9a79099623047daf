"""The SPH piston's wave near the paddle, with and without active absorption, against Biesel.

The logic is :mod:`sphflume.studies.pages.paddle_output`; this file is its entry point.
"""

from sphflume.studies.pages.paddle_output import main

if __name__ == "__main__":
    main()
