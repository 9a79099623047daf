"""Run records out of the tree: what is kept is small, and every page regenerates from it.

Everything tracked other than Python code, the case TOML files and the documentation's text is
at most 3 MB in all (measured as the project's hook measures it), and each page that a page
writer of ``sphflume/studies/pages`` writes from kept records is written again here, into a
temporary folder, from those records alone, and must equal the committed page (but for the
commit and CPU of the writing, which a page names in its header). The pages that only a new
run of the solver can write again are listed in ``NEEDS_THE_SOLVER`` and say so themselves.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# the project's hook: tracked files other than source and text, in whole MB
HOOK = (
    "git ls-files -z | xargs -0 -r stat -c '%s %n' | awk '$2 !~ "
    "/\\.(py|toml|md|rst|txt|cfg|ini|ya?ml)$/ {s+=$1} END {print int(s/1000000)}'"
)
LIMIT_MB = 3
SOURCE = re.compile(r"\.(py|toml|md|rst|txt|cfg|ini|ya?ml)$")


def _tracked() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    found = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
    ).stdout
    return [name for name in found.decode().split("\0") if name]


def test_tracked_records_and_figures_are_at_most_3_mb() -> None:
    sizes = {
        name: (ROOT / name).stat().st_size
        for name in _tracked()
        if not SOURCE.search(name) and (ROOT / name).is_file()
    }
    total = sum(sizes.values())
    largest = sorted(sizes.items(), key=lambda item: -item[1])[:10]
    assert total // 1_000_000 <= LIMIT_MB, (
        f"{total:,} bytes of tracked records and figures (the limit: {LIMIT_MB} MB); the "
        f"largest: {largest}"
    )
    if shutil.which("awk") and shutil.which("xargs") and shutil.which("stat"):
        hook = subprocess.run(HOOK, shell=True, cwd=ROOT, capture_output=True, text=True)
        assert int(hook.stdout.strip()) <= LIMIT_MB, hook.stdout


def _without_writing(text: str) -> str:
    """The page less the commit, CPU and date of its writing (its runs' stay)."""
    text = re.sub(
        r" at commit [0-9a-f]{7,40}( \(with uncommitted changes\))? on [^.\n]+\.", ".", text
    )
    return re.sub(r"^- page written [^`\n]* by `", "- page written by `", text, flags=re.M)


def _figures_into(module, folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The module's figures (its Path constants of .png files) written into ``folder``."""
    for name, value in vars(module).items():
        if isinstance(value, Path) and value.suffix == ".png":
            monkeypatch.setattr(module, name, folder / value.name)


def _page_of(module_name: str) -> Callable[[Path, pytest.MonkeyPatch], tuple[str, Path]]:
    """A writer whose ``page()`` returns the page's text (and PAGE names the committed one)."""

    def write(folder: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[str, Path]:
        module = __import__(f"sphflume.studies.pages.{module_name}", fromlist=["page"])
        _figures_into(module, folder, monkeypatch)
        return module.page(), module.PAGE

    return write


def _saville_convergence(folder: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[str, Path]:
    from sphflume.studies.pages import saville_convergence

    out, page = folder / "batch", folder / "VALIDATION.md"
    code = saville_convergence.main(["--collect", "--out", str(out), "--page", str(page)])
    assert code == 0
    shown = page.read_text(encoding="utf-8").replace(f" --out {out} --page {page}", "")
    shown = shown.replace(str(out), "runs/saville_convergence")
    return shown, saville_convergence.DEFAULT_PAGE


def _saville_diagnosis(folder: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[str, Path]:
    from sphflume.studies.pages import saville_diagnosis_page

    text, _ = saville_diagnosis_page.page(collect=True)
    return text, saville_diagnosis_page.PAGE


WRITERS = {
    "saville_long_runs": _page_of("saville_long_runs"),
    "irregular_overtopping": _page_of("irregular_overtopping"),
    "irregular_flume": _page_of("irregular_flume"),
    "irregular_resolution": _page_of("irregular_resolution"),
    "paddle_output": _page_of("paddle_output"),
    "absorber_evanescent": _page_of("absorber_evanescent"),
    "saville_convergence": _saville_convergence,
    "saville_diagnosis_page": _saville_diagnosis,
}

# the page writers whose pages only a new run of the solver writes again: their runs' folders
# were never kept in git (each page says so)
NEEDS_THE_SOLVER = (
    "bench",
    "hydrostatic_drift",
    "profile_step",
    "saville_diagnosis",  # runs only; saville_diagnosis_page writes the page
    "second_order_generation",
    "sloshing_decay",
    "still_water_level",
    "water_swelling",
    "wave_decay",
    "wavemaker_absorption",
)


# the committed pages of those writers, which say that they are not written from kept records
PAGES_OF_NEW_RUNS = (
    "docs/validation/second_order_generation.md",
    "docs/validation/still_water_level.md",
    "docs/validation/water_swelling.md",
    "docs/validation/wavemaker_absorption.md",
)


@pytest.mark.parametrize("page", PAGES_OF_NEW_RUNS)
def test_a_page_of_runs_not_kept_says_so(page: str) -> None:
    from sphflume.studies.records import NOT_KEPT

    assert NOT_KEPT in (ROOT / page).read_text(encoding="utf-8")


def test_every_page_writer_is_checked_or_listed() -> None:
    folder = ROOT / "sphflume" / "studies" / "pages"
    modules = {path.stem for path in folder.glob("*.py")} - {"__init__"}
    helpers = {"saville_convergence_page", "saville_diagnosis_tables"}  # parts of a writer
    assert modules - helpers == set(WRITERS) | set(NEEDS_THE_SOLVER)


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_the_page_regenerates_from_what_is_kept(
    writer: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("matplotlib")
    written, committed = WRITERS[writer](tmp_path, monkeypatch)
    expected = committed.read_text(encoding="utf-8")
    assert _without_writing(written) == _without_writing(expected), (
        f"{committed.relative_to(ROOT)} differs from what its writer makes of the kept records"
    )
