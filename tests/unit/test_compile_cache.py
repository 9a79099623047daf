"""numba's cache is kept per version of sphflume's sources."""

from __future__ import annotations

import os
import subprocess
import sys

from sphflume.runtime import compile_cache


def test_numba_caches_where_the_environment_says() -> None:
    # numba re-reads its configuration from the environment: the two must agree
    import numba

    assert os.environ["NUMBA_CACHE_DIR"]
    assert os.environ["NUMBA_CACHE_DIR"] == numba.config.CACHE_DIR


def test_a_change_to_any_source_file_changes_the_folder(tmp_path, monkeypatch) -> None:
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "a.py").write_text("x = 1\n")
    (package / "sub" / "b.py").write_text("y = 2\n")
    monkeypatch.setattr(compile_cache, "PACKAGE", package)
    before = compile_cache.sources_digest()
    assert compile_cache.sources_digest() == before  # the same sources, the same folder
    (package / "sub" / "b.py").write_text("y = 3\n")  # a file the jitted loop only calls into
    assert compile_cache.sources_digest() != before


def test_a_fresh_process_caches_everything_outside_the_source_tree(tmp_path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["SPHFLUME_CACHE_DIR"] = str(tmp_path)
    code = (
        "import sphflume, numba; from sphflume.sph.kernels import kernel_gradient_factors, "
        "make_kernel; import numpy as np; "
        "kernel_gradient_factors(make_kernel('wendland_c2', 0.1), np.ones(3) * 0.05); "
        "print(numba.config.CACHE_DIR)"
    )
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    folder = done.stdout.strip().splitlines()[-1]
    assert folder.startswith(str(tmp_path))
    cached = [p.name for p in (tmp_path).rglob("*.nbi")]
    # the role implementations (overloads) are cached there too, not beside the sources
    assert any(name.startswith("kernels._wendland_c2_gradient_factor") for name in cached)


def test_old_versions_are_pruned(tmp_path) -> None:
    for k in range(compile_cache.KEPT_VERSIONS + 3):
        (tmp_path / f"{k:016x}").mkdir()
        os.utime(tmp_path / f"{k:016x}", (k, k))
    (tmp_path / "not-a-version").mkdir()
    current = tmp_path / ("f" * 16)
    current.mkdir()
    compile_cache._prune(current)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert "not-a-version" in left and current.name in left
    assert len(left) == compile_cache.KEPT_VERSIONS + 2
    assert f"{0:016x}" not in left  # the least recently used went
