"""Writing files so that a failure never leaves a half-written one in place.

Each writer makes a temporary file beside the target (same folder, so the same file
system) and renames it over the target: a reader sees the old file or the new one, never
a part. The target should have been checked first (:mod:`labs.output`): the rename
replaces whatever is at the path, so a device or a folder must be refused before.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def _public(path: str | os.PathLike) -> None:
    # mkstemp makes the file private (0600); give it the permissions a plain write would
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, so a writer that chooses the format
    by the suffix still can) to write; renamed over ``path`` when the block ends without
    an error, removed otherwise."""
    target = Path(path)
    fd, temporary = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.stem}.", suffix=f".tmp{target.suffix}"
    )
    os.close(fd)
    try:
        yield Path(temporary)
        _public(temporary)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def write_bytes_atomically(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it over ``path``."""
    with atomic_path(path) as temporary:
        temporary.write_bytes(data)


def write_text_atomically(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to a temporary file beside ``path``, then rename it over it."""
    write_bytes_atomically(path, text.encode("utf-8"))
