"""``python -m sphflume.simulation.compile_child``: compile a case's kernels into the cache,
then exit.

The case arrives on standard input as JSON, ``{"case": <the case as data>, "source": <its
file>}``; :func:`sphflume.runtime.compile_cache.compiling_refused` says why a run compiles in
a child.
"""

from __future__ import annotations

import json
import sys

from sphflume.build.setup import build_setup
from sphflume.case.io import validate_case
from sphflume.simulation.warm_up import exercise_kernels


def main() -> int:

    data = json.loads(sys.stdin.read())
    exercise_kernels(build_setup(validate_case(data["case"], data["source"]), data["source"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
