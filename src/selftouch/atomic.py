"""The one writer of every file selftouch makes: atomic, never through a planted link.

:func:`atomic_file` writes to a new file of a unique name beside the target
(``.<name>.<16 hex>.tmp``), created with ``O_CREAT | O_EXCL | O_NOFOLLOW`` (so neither a planted file
nor a planted link at a predictable name is ever written through), flushes and fsyncs it and renames
it onto the target (a rename replaces a link at the target itself, never what it points to).

Modes: the temporary file is created with mode ``0o666``, which the kernel masks by the process
umask (0644 under the usual 022; a directory's default ACL applies instead where one is set). The
umask is therefore never read: reading it with ``os.umask`` means setting it, for every thread of the
process, and a concurrent writer could create a file under the wrong mask.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_file", "atomic_write", "reserve_temporary", "FILE_MODE"]

#: The mode files are created with, before the umask: ``0o666 & ~umask`` is what they get.
FILE_MODE = 0o666

_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


@contextlib.contextmanager
def atomic_file(path: str | Path) -> Iterator[IO[bytes]]:
    """A binary file whose content replaces ``path`` atomically when the block ends without error.

    The content goes to a new file of a unique name beside ``path`` (``.<name>.<16 hex>.tmp``),
    created with ``O_CREAT | O_EXCL | O_NOFOLLOW`` and mode ``0o666`` masked by the umask; it is
    flushed, fsync'ed and renamed onto ``path`` (a rename replaces a link at ``path`` itself, never
    its target). On an error the temporary file is removed and ``path`` is left as it was.
    """
    fd, tmp = _create_temporary(Path(path))
    try:
        with os.fdopen(fd, "wb") as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _create_temporary(path: Path, suffix: str = "") -> tuple[int, Path]:
    """A new, empty file of a unique name beside ``path``, and its descriptor (open for writing)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | _O_NOFOLLOW | _O_CLOEXEC
    for _ in range(100):
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(8)}.tmp{suffix}")
        try:
            return os.open(tmp, flags, FILE_MODE), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {path}")  # pragma: no cover


def reserve_temporary(path: str | Path, suffix: str = "") -> Path:
    """A new, empty regular file of a unique name beside ``path`` (created like
    :func:`atomic_file`'s), for a writer that needs a file name (e.g. ffmpeg): the caller writes
    it, then ``os.replace``-s it onto ``path`` or removes it."""
    fd, tmp = _create_temporary(Path(path), suffix)
    os.close(fd)
    return tmp


def atomic_write(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (through :func:`atomic_file`)."""
    with atomic_file(path) as handle:
        handle.write(data)
