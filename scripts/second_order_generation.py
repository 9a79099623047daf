"""Second-order generation, measured: the free second harmonic along a flat flume.

The logic is :mod:`sphflume.studies.pages.second_order_generation`; this file is its entry point.
"""

from sphflume.studies.pages.second_order_generation import main

if __name__ == "__main__":
    main()
