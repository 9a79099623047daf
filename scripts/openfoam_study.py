"""The Saville configurations in the OpenFOAM flume: export, run (resuming), read back.

    python scripts/openfoam_study.py --work /scratch/openfoam --config 1 --dx 0.1 0.07 0.05
    python scripts/openfoam_study.py --work /scratch/openfoam --read-only   # summaries only

Each run's case folder is ``WORK/config{N}_dx{DX}``; what regenerates the Saville page
(summary.json, the per-wave table, the decimated gauge and crest series) is kept under
``docs/validation/openfoam_runs/config{N}_dx{DX}/``. Runs go one after another on one core;
a run that was stopped resumes from its last written time when the script is run again.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sphflume.export.openfoam_study import run_study

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True, help="folder of the case folders")
    parser.add_argument("--config", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--dx", type=float, nargs="+", default=[0.1])
    parser.add_argument(
        "--wave-height",
        type=float,
        default=None,
        help="the inlet wave's height (m); default: the case's (the height sphflume's paddle "
        "is asked for: OpenFOAM's inlet wave of 1.0 m reaches x = 7 m as high as sphflume's)",
    )
    parser.add_argument("--duration", type=float, default=40.0)
    parser.add_argument("--read-only", action="store_true", help="read what has run; run nothing")
    args = parser.parse_args()
    run_study(
        ROOT,
        args.work,
        args.config,
        args.dx,
        wave_height=args.wave_height,
        duration=args.duration,
        run=not args.read_only,
    )


if __name__ == "__main__":
    main()
