"""Atomic file writes: a temporary file next to the destination, renamed when complete."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_path", "atomic_paths", "current_umask", "write_text"]


def current_umask() -> int:
    """The process's file-mode creation mask, read without changing it.

    Linux reports it in ``/proc/self/status``; elsewhere it is read by setting and
    restoring it (``os.umask`` has no getter), which another thread creating a file in
    the same instant could observe.

    Examples
    --------
    >>> 0 <= current_umask() <= 0o777
    True
    """
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o077)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(dest: str | os.PathLike[str], suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path in ``dest``'s folder; on success it replaces ``dest``.

    The file gets the mode a plain ``open`` would give it (``0o666`` less the umask), not
    the ``0o600`` of a temporary file. On any exception the temporary file is removed and
    ``dest`` is left untouched.
    """
    dest = Path(dest)
    folder = dest.parent if str(dest.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"{dest}: the folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=suffix or dest.suffix, dir=folder)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~current_umask())
        os.replace(tmp_path, dest)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def atomic_paths(dests: list[Path], suffixes: list[str]) -> Iterator[list[Path]]:
    """Temporary paths next to each of ``dests``; only when the block completes are they all
    renamed over their destinations (all outputs or none: on any exception every temporary
    file is removed and no destination is touched).

    The temporaries sit in their destinations' folders, so each rename is one ``os.replace``
    on one file system; the destinations are checked first (distinct, not folders).
    """
    dests = [Path(d) for d in dests]
    if len({os.path.abspath(d) for d in dests}) < len(dests):
        raise ValueError(f"outputs: the same path given twice ({', '.join(map(str, dests))})")
    with contextlib.ExitStack() as stack:
        tmps = [stack.enter_context(_temporary(d, s)) for d, s in zip(dests, suffixes, strict=True)]
        yield tmps
        mode = 0o666 & ~current_umask()
        for tmp in tmps:
            os.chmod(tmp, mode)
        for tmp, dest in zip(tmps, dests, strict=True):
            os.replace(tmp, dest)


@contextlib.contextmanager
def _temporary(dest: Path, suffix: str) -> Iterator[Path]:
    """A temporary file in ``dest``'s folder, removed on leaving unless renamed away."""
    folder = dest.parent if str(dest.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"{dest}: the folder {folder} does not exist")
    if dest.is_dir():
        raise IsADirectoryError(f"{dest}: a folder is in the way of the output file")
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=suffix or dest.suffix, dir=folder)
    os.close(fd)
    try:
        yield Path(tmp)
    finally:
        Path(tmp).unlink(missing_ok=True)


def write_text(dest: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``dest`` atomically (UTF-8)."""
    with atomic_path(dest) as tmp:
        tmp.write_text(text, encoding="utf-8")
