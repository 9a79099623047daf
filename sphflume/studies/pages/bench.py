"""Solver throughput: particle-steps and pair interactions per second of fixed scenes, on 1
and 2 threads, on a quiet machine and beside a foreign busy process.

Scenes: the dam break (cases/dam_break.toml: Wendland C2, h = 2 dx, delta-SPH 0.1, artificial
viscosity 0.05, dynamic walls, CFL 0.2) at about 5 k, 20 k and 80 k particles (only
``numerics.particle_spacing`` changes: a/34, a/82, a/180 with a = 0.05715 m the column width),
with the predictor-corrector (two force evaluations per step) and the leapfrog (one); and
Saville's configuration 1 (cases/saville/config1.toml) at dx = 0.05 m (23 k particles) as
shipped (laminar + SPS, Shepard filter) but with the paddle that does not absorb (the speed
issue's scene, from before absorption became the default), with either integrator.

Each (scene, threads, load) runs in a subprocess of its own with NUMBA_NUM_THREADS set, since
numba fixes its thread pool when it starts. There the scene is compiled (or loaded from numba's
cache) by ``warm_up``, whose time is reported; then a fixed number of steps from the initial
state is timed, three times on a fresh model each, and the median is reported. A step is counted
once however many force evaluations it makes; the particle count includes wall particles. Pair
interactions are the pairs closer than the kernel support 2h (each counted once per particle of
the pair, as the gather loops compute them) times the force evaluations. "busy" runs the same
beside one CPU-bound process of another program (a Python loop), started before and stopped
after the measurement. The rounds are interleaved: every configuration once, then again.
As in ``sphflume run``, the thread count is the most a run uses: its
:class:`sphflume.runtime.threads.ThreadGovernor` times the first steps on each candidate count
and keeps the fastest (the probing is inside the timed steps of the first repeat).

    python scripts/bench.py                         # full table on stdout
    python scripts/bench.py --markdown bench.md     # and into a file
    python scripts/bench.py --quick                 # smoke run: small scenes, few steps
    python scripts/bench.py --scenes dam20k dam20k_leapfrog --loads quiet busy
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from sphflume.build.model import make_model
from sphflume.build.setup import build_setup
from sphflume.case.io import read_case
from sphflume.runtime.machine import describe
from sphflume.runtime.threads import ThreadGovernor
from sphflume.simulation.warm_up import warm_up
from sphflume.sph.kernels import support_radius
from sphflume.studies.pages import REPOSITORY

ROOT = REPOSITORY

COLUMN_WIDTH = 0.05715  # a of the dam break [m]


@dataclass(frozen=True)
class Scene:
    name: str
    case: str
    overrides: tuple[str, ...] = ()


LEAPFROG = ('numerics.integrator="leapfrog"',)
# the shipped cases' integrator since they took the leapfrog; the scenes name theirs
PREDICTOR_CORRECTOR = ('numerics.integrator="predictor_corrector"',)


def _dam_break(
    n_across: int, label: str, integrator: tuple[str, ...] = PREDICTOR_CORRECTOR
) -> Scene:
    spacing = COLUMN_WIDTH / n_across
    scheme = ", leapfrog" if integrator == LEAPFROG else ", predictor-corrector"
    return Scene(
        f"dam break {label} (dx = a/{n_across}{scheme})",
        "cases/dam_break.toml",
        (f"numerics.particle_spacing={spacing!r}", *integrator),
    )


SAVILLE = "cases/saville/config1.toml"
# the speed issue's scene, as its targets were set: the paddle without absorption (on by
# default since; it adds a gauge reading per step, README)
REFLECTING = ('wavemaker.absorption="none"',)
SCENES = {
    "dam5k": _dam_break(34, "5k"),
    "dam20k": _dam_break(82, "20k"),
    "dam20k_leapfrog": _dam_break(82, "20k", LEAPFROG),
    "dam80k": _dam_break(180, "80k"),
    "saville20k": Scene(
        "Saville config 1 (dx = 0.05 m, predictor-corrector)",
        SAVILLE,
        (*PREDICTOR_CORRECTOR, *REFLECTING),
    ),
    "saville20k_leapfrog": Scene(
        "Saville config 1 (dx = 0.05 m, leapfrog)", SAVILLE, (*LEAPFROG, *REFLECTING)
    ),
}
QUICK_SCENES = ("dam5k", "saville20k_leapfrog")
LOADS = ("quiet", "busy")


def measure(scene: Scene, steps: int, repeats: int) -> dict:
    """Compile and time ``scene`` in this process (the worker side)."""
    import numba
    import numpy as np

    setup = build_setup(read_case(ROOT / scene.case, overrides=scene.overrides))
    governor = ThreadGovernor(numba.get_num_threads())  # as sphflume run has it
    compile_time = warm_up(setup)
    times, simulated, evaluations, builds = [], [], [], []
    for _ in range(repeats):
        model = make_model(setup)
        t = 0.0
        started = time.perf_counter()
        for _ in range(steps):
            step_started = time.perf_counter()
            dt = model.rates_and_timestep(t)
            model.advance(t, dt)
            t += dt
            governor.record(time.perf_counter() - step_started)
        times.append(time.perf_counter() - started)
        simulated.append(t)
        evaluations.append(model.force_evaluations / model.steps)
        builds.append(model.neighbours.builds)
    k = times.index(statistics.median_low(times))  # the median run, all numbers from it
    p = model.particles
    n = int(p.x.size)
    start, index = model.neighbour_list(p)
    i = np.repeat(np.arange(n), np.diff(start))
    j = index.astype(np.int64)
    r2 = (p.x[i] - p.x[j]) ** 2 + (p.z[i] - p.z[j]) ** 2
    pairs = int(np.count_nonzero(r2 < support_radius(model.physics.kernel) ** 2))
    return {
        "particles": n,
        "threads": governor.candidates[0],
        "threads_chosen": governor.chosen,
        "evaluations_per_step": evaluations[k],
        "pair_interactions_per_s": pairs * evaluations[k] * steps / times[k],
        "compile_s": compile_time,
        "seconds": times[k],
        "particle_steps_per_s": n * steps / times[k],
        "wall_per_simulated_s": times[k] / simulated[k],
        "steps": steps,
        "list_builds": builds[k],
        "all_seconds": times,
    }


@contextmanager
def foreign_load(load: str):
    """A CPU-bound process of another program beside the measurement ("busy"), or none."""
    if load == "quiet":
        yield
        return
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)  # let it reach full speed
        yield
    finally:
        busy.kill()
        busy.wait()


def run_worker(key: str, threads: int, steps: int, repeats: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    command = [
        sys.executable,
        __file__,
        "--worker",
        key,
        "--steps",
        str(steps),
        "--repeats",
        str(repeats),
    ]
    done = subprocess.run(command, env=env, capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"{key} on {threads} threads failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def machine(outputs: tuple[str, ...] = ()) -> dict:
    """CPU, commit and library versions (sphflume.runtime.machine.describe) of this checkout."""

    return describe(outputs, ROOT)


def markdown(info: dict, rows: list[tuple[Scene, str, dict]], steps: int, repeats: int) -> str:
    cores = f"{info['cores']} cores, " if info["cores"] else ""
    lines = [
        "# sphflume benchmark",
        "",
        f"- machine: {info['cpu']} ({cores}{info['logical_cpus']} logical CPUs)",
        f"- commit: {info['commit']}; Python {info['python']}, numba {info['numba']}",
        f"- {steps} steps from the initial state, median of {repeats} runs in each round; the "
        "row is the lower median over the rounds (of two: the faster), every round's figure "
        "in the last column; a step with its force evaluations counts once; compile = "
        "warm_up (numba cache as found)",
        "",
        "| scene | particles | threads (kept) | load | force evaluations/step | compile (s) "
        "| pair interactions/s | particle-steps/s | wall s per simulated s | ms/step "
        "| steps timed | list builds | particle-steps/s of each round |",
        "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for scene, load, r in rows:
        lines.append(
            f"| {scene.name} | {r['particles']:,} | {r['threads']} ({r['threads_chosen']}) "
            f"| {load} "
            f"| {r['evaluations_per_step']:.3g} | {r['compile_s']:.2f} "
            f"| {r['pair_interactions_per_s'] / 1e6:.0f} M "
            f"| {r['particle_steps_per_s'] / 1e6:.2f} M | {r['wall_per_simulated_s']:,.0f} "
            f"| {1e3 * r['seconds'] / r['steps']:.2f} | {r['steps']} | {r['list_builds']} "
            f"| {', '.join(f'{v / 1e6:.2f} M' for v in r.get('rounds', []))} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: 2 scenes, 5 steps, once")
    parser.add_argument("--steps", type=int, help="steps timed per run (default 100; quick 5)")
    parser.add_argument("--repeats", type=int, help="runs per measurement (default 3; quick 1)")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--loads", nargs="+", choices=LOADS, default=list(LOADS))
    parser.add_argument("--rounds", type=int, default=1, help="interleaved rounds (median)")
    parser.add_argument("--scenes", nargs="+", choices=sorted(SCENES), help="default: all")
    parser.add_argument("--markdown", type=Path, help="also write the table to this file")
    parser.add_argument("--worker", choices=sorted(SCENES), help=argparse.SUPPRESS)
    args = parser.parse_args()
    steps = args.steps or (5 if args.quick else 100)
    repeats = args.repeats or (1 if args.quick else 3)
    if args.worker:
        print(json.dumps(measure(SCENES[args.worker], steps, repeats)))
        return
    keys = args.scenes or (QUICK_SCENES if args.quick else tuple(SCENES))
    configs = [(k, t, load) for k in keys for load in args.loads for t in args.threads]
    results: dict[tuple, list[dict]] = {c: [] for c in configs}
    for _ in range(args.rounds):
        for key, threads, load in configs:
            with foreign_load(load):
                result = run_worker(key, threads, steps, repeats)
            results[key, threads, load].append(result)
            print(
                f"{SCENES[key].name}, {threads} thread(s), {load}: "
                f"{result['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s",
                file=sys.stderr,
            )
    rows = []
    for (key, _, load), found in results.items():
        median = dict(sorted(found, key=lambda r: r["seconds"])[(len(found) - 1) // 2])
        median["rounds"] = [r["particle_steps_per_s"] for r in found]
        rows.append((SCENES[key], load, median))
    table = markdown(machine(), rows, steps, repeats)
    print(table, end="")
    if args.markdown:
        args.markdown.write_text(table, encoding="utf-8")
