"""Where a step's time goes: each pass of the hot loop timed over a stretch of a real run.

The scene is built as ``sphflume run`` builds it and run for ``--steps`` steps through the
:class:`sphflume.simulation.loop.Simulation` (probes, monitor and output schedule included, no
files kept); every pass is wrapped in a timer. Reported per pass: milliseconds per step and
share of the step. Pair interactions per second count the pairs closer than the kernel support
(those that enter the sums) once per force evaluation.

    python scripts/profile_step.py                              # Saville config 1, dx 0.05
    python scripts/profile_step.py --case cases/dam_break.toml \
        --set numerics.particle_spacing=0.000697
    python scripts/profile_step.py --threads 2 --steps 400
    python scripts/profile_step.py --from-run runs/saville_diagnosis/leapfrog_dx0.05 \
        --set run.duration=60   # a developed flow (duration past the checkpoint)


The logic is :mod:`sphflume.studies.pages.profile_step`; this file parses the options and
sets the thread count before numba starts.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", default="cases/saville/config1.toml")
    parser.add_argument("--set", action="append", default=[], dest="overrides")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--skip", type=float, default=0.0, help="simulated s run before timing")
    parser.add_argument(
        "--from-run",
        type=Path,
        help="start from the checkpoint of this run folder (same case and dx): the waves, "
        "breaking and overtopping of a developed flow rather than water at rest",
    )
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    # numba reads NUMBA_NUM_THREADS once, when sphflume first imports it
    from sphflume.studies.pages.profile_step import profile

    for line in profile(
        args.case, args.overrides, args.steps, args.skip, args.threads, args.from_run
    ):
        print(line)


if __name__ == "__main__":
    main()
