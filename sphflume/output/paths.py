"""Checks of the paths a command will write, made before anything is written.

A command that would fail half way (a folder that is a file, a parent that does not exist, a
disk the user may not write) is refused at its start with one line naming the path and what is
wrong, rather than with the traceback of the first write that fails.
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

__all__ = ["file_problem", "folder_problem"]


def folder_problem(path: Path, *, create: bool = True) -> str | None:
    """Why ``path`` cannot be used as an output folder, or None when it can.

    With ``create`` the folder (and its missing parents) may be made by the command; the
    nearest existing ancestor must then be a writable folder. Nothing is left behind.
    """
    if path.exists():
        if not path.is_dir():
            return f"{path} is a file, not a folder"
        return _unwritable(path)
    if not create:
        return f"{path} does not exist"
    ancestor = _nearest_existing(path)
    if not ancestor.is_dir():
        return f"{ancestor} is a file, so the folder {path} cannot be made inside it"
    problem = _unwritable(ancestor)
    return None if problem is None else f"cannot make the folder {path}: {problem}"


def file_problem(path: Path) -> str | None:
    """Why a file cannot be written at ``path`` (its folder must exist), or None."""
    if path.is_dir():
        return f"{path} is a folder, not a file"
    folder = path.parent
    if not folder.exists():
        return f"the folder {folder} does not exist (make it first)"
    if not folder.is_dir():
        return f"{folder} is a file, not a folder"
    return _unwritable(folder)


def _nearest_existing(path: Path) -> Path:
    path = path.absolute()
    while not path.exists():
        path = path.parent
    return path


def _unwritable(folder: Path) -> str | None:
    """Try to create (and at once remove) a file in ``folder``: the only test that sees
    permissions, read-only file systems and full quotas alike, for any user."""
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".sphflume-write-test-"):
            pass
    except OSError as error:
        reason = error.strerror or os.strerror(error.errno or errno.EIO)
        return f"{folder} is not writable ({reason})"
    return None
