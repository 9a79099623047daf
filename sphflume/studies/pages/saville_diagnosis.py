"""Why sphflume and DualSPHysics disagree on Saville configuration 1: the runs of the diagnosis.

Every variant is configuration 1 (cases/saville/config1.toml) with a few settings changed (the
``VARIANTS`` table), run with gauges every 2 m from the paddle to the toe, on the crest, and
every 0.5 m over the surf zone, and snapshots every 0.1 s (for the run-up and the wall gap).
Run folders go to ``runs/saville_diagnosis/<variant>``; a completed one, or one whose record is
kept in ``cases/saville/diagnosis``, is skipped (``--rerun`` runs it again), so the command
continues where it stopped (on a fresh checkout too). ``--jobs`` runs that many at once, with
``--threads`` threads each (default 1).

    python scripts/saville_diagnosis.py --list
    python scripts/saville_diagnosis.py --variants defaults dsph_b --jobs 2
    python scripts/saville_diagnosis.py --group sweep --jobs 2

The analysis of the finished runs and the page are ``scripts/saville_diagnosis_page.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.bench import machine

ROOT = REPOSITORY

CASE = "cases/saville/config1.toml"
OUT = ROOT / "runs" / "saville_diagnosis"
KEPT = ROOT / "cases" / "saville" / "diagnosis"  # the records of analysed runs (in git)

GAUGE_X = sorted({2.0 * k for k in range(1, 12)} | {14.0 + 0.5 * k for k in range(29)} | {28.85})


def gauges_override() -> str:
    """The case's two gauges (offshore at 7 m, toe) and the diagnosis gauges, as a --set."""
    names = {7.0: "offshore", 24.6: "toe", 28.85: "crest"}
    entries = ['{name="offshore",x=7.0}', '{name="toe",x=24.6}']
    for x in GAUGE_X:
        if x in (7.0, 24.6):
            continue
        name = names.get(x, f"x{x:g}".replace(".", "_"))
        entries.append(f'{{name="{name}",x={x!r}}}')
    return "gauges=[" + ",".join(entries) + "]"


DSPH_B = (
    'viscosity={kind="artificial",alpha=0.01}',
    'numerics.density_treatment={kind="delta_sph",delta=0.1}',
    'numerics.integrator="symplectic"',
)
SEED = (
    'numerics.kernel="quadratic"',
    "numerics.smoothing_ratio=1.3",
    'walls={kind="repulsive"}',
    "fluid.sound_speed_coefficient=16",
    "wavemaker.ramp_periods=0",
)
# name: (group, what it changes from the defaults, --set values)
VARIANTS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "defaults": ("sweep", "sphflume defaults", ()),
    "kernel_quadratic": ("sweep", "kernel quadratic", ('numerics.kernel="quadratic"',)),
    "kernel_cubic": ("sweep", "kernel cubic spline", ('numerics.kernel="cubic_spline"',)),
    "h_1.3": ("sweep", "h/dx 1.3", ("numerics.smoothing_ratio=1.3",)),
    "h_1.5": ("sweep", "h/dx 1.5", ("numerics.smoothing_ratio=1.5",)),
    "walls_repulsive": ("sweep", "repulsive walls", ('walls={kind="repulsive"}',)),
    "visc_art_0.01": (
        "sweep",
        "artificial viscosity alpha 0.01",
        ('viscosity={kind="artificial",alpha=0.01}',),
    ),
    "visc_art_0.05": (
        "sweep",
        "artificial viscosity alpha 0.05",
        ('viscosity={kind="artificial",alpha=0.05}',),
    ),
    "c0_16": ("sweep", "c0 16 sqrt(gd)", ("fluid.sound_speed_coefficient=16",)),
    "c0_20": ("sweep", "c0 20 sqrt(gd)", ("fluid.sound_speed_coefficient=20",)),
    "delta_sph": (
        "sweep",
        "delta-SPH 0.1 (no Shepard filter)",
        ('numerics.density_treatment={kind="delta_sph",delta=0.1}',),
    ),
    "density_none": (
        "sweep",
        "no density treatment",
        ('numerics.density_treatment={kind="none"}',),
    ),
    "symplectic": ("sweep", "symplectic integrator", ('numerics.integrator="symplectic"',)),
    "leapfrog": ("sweep", "leapfrog integrator", ('numerics.integrator="leapfrog"',)),
    # the same two again at a later commit whose pair sums add in another order: how far
    # round-off alone, grown by the flow, moves the results
    "defaults_rerun": ("rerun", "sphflume defaults, rerun at a later commit", ()),
    "leapfrog_rerun": (
        "rerun",
        "leapfrog integrator, rerun at a later commit",
        ('numerics.integrator="leapfrog"',),
    ),
    "dsph_b": ("dsph", "DualSPHysics B's settings (alpha 0.01, delta-SPH 0.1, symplectic)", DSPH_B),
    "dsph_a": (
        "dsph",
        "DualSPHysics A's settings (B with h/dx 1.7, c0 20 sqrt(gd))",
        (*DSPH_B, "numerics.smoothing_ratio=1.7", "fluid.sound_speed_coefficient=20"),
    ),
    "seed": (
        "seed",
        "the seed paper's settings (quadratic, h/dx 1.3, repulsive, c0 16, no ramp)",
        SEED,
    ),
    "dsph_b_rc_0.6": (
        "freeboard",
        "DualSPHysics B's settings, Rc 0.6 m",
        (*DSPH_B, "flume.shape.crest_freeboard=0.6"),
    ),
    "dsph_b_rc_0.7": (
        "freeboard",
        "DualSPHysics B's settings, Rc 0.7 m",
        (*DSPH_B, "flume.shape.crest_freeboard=0.7"),
    ),
    "dsph_b_rc_0.8": (
        "freeboard",
        "DualSPHysics B's settings, Rc 0.8 m",
        (*DSPH_B, "flume.shape.crest_freeboard=0.8"),
    ),
    "runup_c1": (
        "runup",
        "defaults, crest out of reach (Rc 3 m): run-up on the 1:3 face, ds 0.75 m",
        ("flume.shape.crest_freeboard=3.0", "flume.wall_height=7.0"),
    ),
    "runup_c3": (
        "runup",
        "defaults, crest out of reach (Rc 3 m): run-up on the 1:3 face, ds 1.5 m",
        ("flume.shape.crest_freeboard=3.0", "flume.shape.toe_depth=1.5", "flume.wall_height=7.0"),
    ),
}


def variant_overrides(name: str, dx: float) -> list[str]:
    overrides = [f"numerics.particle_spacing={dx!r}", gauges_override()]
    overrides += ["output.snapshot_interval=0.1", *VARIANTS[name][2]]
    return overrides


def folder(name: str, dx: float) -> Path:
    return OUT / f"{name}_dx{dx:g}"


def completed(path: Path) -> bool:
    summary = path / "summary.json"
    return summary.exists() and json.loads(summary.read_text())["status"] == "completed"


def kept(out: Path) -> bool:
    """Whether the run's record is kept in git from a run that ended (not one interrupted)."""
    record = KEPT / f"{out.name}.json"
    return record.exists() and json.loads(record.read_text())["status"] != "interrupted"


def claimed(out: Path) -> bool:
    """Whether a live process (another invocation of this script) is running this variant."""
    claim = out / "claimed_by"
    if not claim.exists():
        return False
    try:
        os.kill(int(claim.read_text()), 0)
    except (ValueError, ProcessLookupError, PermissionError):
        return False
    return True


def run_variant(
    name: str, dx: float, duration: float | None, threads: int = 1, rerun: bool = False
) -> str:
    out = folder(name, dx)
    if completed(out) or (kept(out) and not rerun):
        return f"{out.name}: done earlier"
    if claimed(out):
        return f"{out.name}: running elsewhere"
    sphflume = str(Path(sys.executable).with_name("sphflume"))
    command = [sphflume, "run", CASE, "--out", str(out), "--threads", str(threads)]
    for value in variant_overrides(name, dx):
        command += ["--set", value]
    if duration is not None:
        command += ["--set", f"run.duration={duration!r}"]
    if (out / "checkpoint.h5").exists():
        command.append("--resume")
    elif out.exists():
        command.append("--overwrite")
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out.mkdir(parents=True, exist_ok=True)
    record = {"commit": machine()["commit"], "command": " ".join(command[1:])}
    (out / "diagnosis_run.json").write_text(json.dumps(record, indent=1), encoding="utf-8")
    log = ROOT / "logs" / f"diagnosis_{out.name}.log"
    log.parent.mkdir(exist_ok=True)
    started = time.time()
    with log.open("w") as stream:
        process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=stream, stderr=stream)
        (out / "claimed_by").write_text(str(process.pid))
        process.wait()
    return f"{out.name}: exit {process.returncode} after {time.time() - started:.0f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--variants", nargs="+", choices=sorted(VARIANTS))
    parser.add_argument("--group", choices=sorted({g for g, _, _ in VARIANTS.values()} | {"all"}))
    parser.add_argument("--dx", type=float, default=0.1)
    parser.add_argument("--duration", type=float, help="run.duration (default: the case's 40 s)")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--threads", type=int, default=1, help="threads per run")
    parser.add_argument("--order", nargs="+", help="run these first (then the rest)")
    parser.add_argument(
        "--rerun",
        action="store_true",
        help="run variants whose record is kept too (the page script then replaces the record)",
    )
    parser.add_argument("--list", action="store_true")
    args = parser.parse_args()
    if args.list:
        for name, (group, text, values) in VARIANTS.items():
            print(f"{name:18s} {group:10s} {text}: {' '.join(values) or '-'}")
        return
    names = list(args.variants or [])
    if args.group:
        names += [n for n, (g, _, _) in VARIANTS.items() if g == args.group and n not in names]
    if args.group == "all":
        names = list(VARIANTS)
    if args.order:
        names = [n for n in args.order if n in names] + [n for n in names if n not in args.order]
    if not names:
        parser.error("give --variants or --group")
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for line in pool.map(
            lambda n: run_variant(n, args.dx, args.duration, args.threads, args.rerun), names
        ):
            print(line, flush=True)
