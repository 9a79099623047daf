"""Atomic file replacement: a reader sees either the previous complete file or the new one.

Every output file of a run goes through :func:`atomic_path`: the content is written to a temporary
file in the *same folder* as the target (a rename is only atomic within one file system), flushed
to disk with ``fsync``, and then moved over the target with :func:`os.replace`. A run killed at any
moment (even ``SIGKILL``) therefore never leaves a truncated snapshot, CSV or JSON file behind:
at worst a hidden ``.<name>.<random>.tmp<suffix>`` file, which the next write does not reuse.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text"]

# Permission bits requested for new files; the process umask is applied by the kernel on top,
# so the result matches what a plain ``open(path, "w")`` would give (``mkstemp`` forces 0600).
_NEW_FILE_MODE = 0o666


def _temporary_sibling(target: Path) -> Path:
    """Create an empty, uniquely named hidden file next to ``target`` and return its path.

    The name keeps the target's suffix so writers that pick the format from the extension
    (meshio, for instance) still recognise it, and starts with a dot so that file dialogs and
    globs such as ``*.vtu`` ignore it.
    """
    while True:
        candidate = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp{target.suffix}")
        try:
            fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, _NEW_FILE_MODE)
        except FileExistsError:
            continue
        os.close(fd)
        return candidate


def _fsync_file(path: Path) -> None:
    """Force the file's content to disk, whichever writer produced it."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_directory(folder: Path) -> None:
    """Make a rename inside ``folder`` durable (POSIX only; Windows cannot open directories)."""
    if os.name != "posix":
        return
    # The file itself is already in place; some file systems refuse fsync on a directory
    # (EINVAL), and that must not turn a successful write into an error.
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s new content to; install it atomically on success.

    The temporary file already exists (empty) in the target's folder. The caller, or a
    third-party writer such as ``meshio.write`` or ``h5py.File(tmp, "w")``, writes it completely
    and closes it inside the ``with`` block. On normal exit the file is fsynced and renamed over
    ``path``; if the block raises (including ``KeyboardInterrupt``), the temporary file is removed,
    ``path`` is left untouched and the exception propagates.

    Parameters
    ----------
    path
        Final location of the file. Its folder must exist.

    Yields
    ------
    Path
        The temporary file to write to.

    Examples
    --------
    >>> with atomic_path("run/state.h5") as tmp:  # doctest: +SKIP
    ...     with h5py.File(tmp, "w") as f:
    ...         f["x"] = x
    """
    target = Path(path)
    temporary = _temporary_sibling(target)
    try:
        yield temporary
        _fsync_file(temporary)
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
        raise
    _fsync_directory(target.parent)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Replace the content of ``path`` with ``data`` atomically.

    Parameters
    ----------
    path
        Destination file; its folder must exist.
    data
        The complete new content.
    """
    with atomic_path(path) as temporary, open(temporary, "wb") as stream:
        stream.write(data)
        stream.flush()


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> None:
    """Replace the content of ``path`` with ``text`` atomically.

    No newline translation is done, so files are byte-identical on every platform.

    Parameters
    ----------
    path
        Destination file; its folder must exist.
    text
        The complete new content.
    encoding
        Text encoding, UTF-8 by default.
    """
    atomic_write_bytes(path, text.encode(encoding))
